// OBJ reading and writing: corner syntaxes, relative indices, polygons, normals assigned
// from face corners, vertex colours, round trips and errors with line numbers.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "humanfit/core/mesh_io.h"
#include "mesh_io_test_helpers.h"

namespace humanfit {
namespace {

using testing::errorMessage;
using ::testing::HasSubstr;
using testing::sampleMesh;
using testing::TemporaryDirectory;
using testing::writeFileBytes;

TriangleMesh readObjText(const TemporaryDirectory& folder, const std::string& text) {
  const std::string path = folder.file("mesh.obj");
  writeFileBytes(path, text);
  return readMesh(path);
}

std::string readObjError(const TemporaryDirectory& folder, const std::string& text) {
  return testing::meshReadError(folder, "bad.obj", text);
}

const char* const kSquareAndPentagonVertices =
    "# a square and a pentagon\n"
    "mtllib mesh.mtl\n"
    "o shape\n"
    "v 0 0 0\n"
    "v 1 0 0\n"
    "v 1 1 0\n"
    "v 0 1 0\n"
    "v 0.5 2 0\n"
    "vt 0 0\n"
    "vt 1 0\n"
    "vt 1 1\n"
    "vn 0 0 1\n"
    "vn 0 0 -1\n"
    "g group\n"
    "usemtl skin\n"
    "s 1\n"
    "l 1 2\n";

TEST(ObjRead, CornerSyntaxesRelativeIndicesAndPolygons) {
  TemporaryDirectory folder;
  const TriangleMesh mesh = readObjText(folder, std::string(kSquareAndPentagonVertices) +
                                                    "f 1/1/1 2/2/1 3/3/1 4//1\n"  // a/b/c and a//c
                                                    "f -2 -3 -1 -5/1\n"           // relative; a/b
                                                    "f 4 3 5\n");
  Triangles expected(5, 3);
  expected << 0, 1, 2, 0, 2, 3, 3, 2, 4, 3, 4, 0, 3, 2, 4;
  EXPECT_EQ(mesh.faces, expected);
  EXPECT_EQ(mesh.vertices.row(4), Eigen::RowVector3d(0.5, 2, 0));
  EXPECT_FALSE(mesh.hasColors());
  // Vertex 4 (the pentagon's tip) never gets a corner normal: normals are dropped.
  EXPECT_FALSE(mesh.hasNormals());
}

TEST(ObjRead, ConsistentCornerNormalsBecomeVertexNormals) {
  TemporaryDirectory folder;
  const TriangleMesh mesh = readObjText(folder, std::string(kSquareAndPentagonVertices) +
                                                    "vn 0 0 1\n"  // normal 3 equals normal 1 by value
                                                    "f 1//1 2//1 3//3\n"
                                                    "f 1//3 3//1 4//2 5//2\n");
  ASSERT_TRUE(mesh.hasNormals());
  Points expected(5, 3);
  expected << 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, -1, 0, 0, -1;
  EXPECT_EQ(mesh.normals, expected);
}

TEST(ObjRead, ConflictingCornerNormalsAreDropped) {
  TemporaryDirectory folder;
  const TriangleMesh mesh = readObjText(folder, std::string(kSquareAndPentagonVertices) +
                                                    "f 1//1 2//1 3//1\n"
                                                    "f 1//2 3//2 4//2 5//2\n");
  EXPECT_FALSE(mesh.hasNormals());
  EXPECT_EQ(mesh.numFaces(), 3);
}

TEST(ObjRead, VertexColoursInBothRanges) {
  TemporaryDirectory folder;
  const TriangleMesh unit = readObjText(folder, "v 0 0 0 1 0 0.5\nv 1 0 0 0 1 0\nv 0 1 0 0.2 0.2 0.2\nf 1 2 3\n");
  ASSERT_TRUE(unit.hasColors());
  EXPECT_EQ(unit.colors.row(0).cast<int>(), Eigen::RowVector3i(255, 0, 128));
  EXPECT_EQ(unit.colors.row(2).cast<int>(), Eigen::RowVector3i(51, 51, 51));
  const TriangleMesh bytes = readObjText(folder, "v 0 0 0 255 0 12\nv 1 0 0 0 1 0\nv 0 1 0 1 1 1\nf 1 2 3\n");
  EXPECT_EQ(bytes.colors.row(0).cast<int>(), Eigen::RowVector3i(255, 0, 12));
  EXPECT_EQ(bytes.colors.row(2).cast<int>(), Eigen::RowVector3i(1, 1, 1));
  // Colours on some vertices only are dropped.
  EXPECT_FALSE(readObjText(folder, "v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").hasColors());
}

// Exact round trips of meshes and point clouds: mesh_io_round_trip_test.cpp.

TEST(ObjRead, PointCloudFileIsNotAMesh) {
  TemporaryDirectory folder;
  PointCloud cloud;
  cloud.points = sampleMesh().vertices;
  cloud.normals = sampleMesh().normals;
  const std::string path = folder.file("cloud.obj");
  writePointCloud(cloud, path);
  EXPECT_THAT(errorMessage([&] { readMesh(path); }), HasSubstr("has no faces; read it as a point cloud"));
}

TEST(ObjRead, FacesMayReferToVerticesDefinedLater) {
  TemporaryDirectory folder;
  const TriangleMesh mesh = readObjText(folder, "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
  EXPECT_EQ(mesh.faces, (Triangles(1, 3) << 0, 1, 2).finished());
}

TEST(ObjReadErrors, IndicesOutOfRange) {
  TemporaryDirectory folder;
  const std::string vertices = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n";
  EXPECT_THAT(readObjError(folder, vertices + "f 1 2 3\nf 2 9 3\n"),
              HasSubstr("line 6: face 1 refers to vertex 9 but there are 4 vertices"));
  EXPECT_THAT(readObjError(folder, vertices + "f 1 0 3\n"),
              HasSubstr("line 5: vertex index 0 is invalid (OBJ indices start at 1)"));
  EXPECT_THAT(readObjError(folder, vertices + "f 1 2 -5\n"),
              HasSubstr("line 5: relative vertex index -5 refers before the first vertex (4 defined so far)"));
  EXPECT_THAT(readObjError(folder, vertices + "vn 0 0 1\nf 1//1 2//2 3//1\n"),
              HasSubstr("line 6: face 0 refers to normal 2 but there are 1 normals"));
}

TEST(ObjReadErrors, SyntaxWithLineNumbers) {
  TemporaryDirectory folder;
  EXPECT_THAT(readObjError(folder, "v 0 0 0\nv 1 x1 0\n"), HasSubstr("line 2: cannot parse 'x1' as a number"));
  EXPECT_THAT(readObjError(folder, "v 0 0\n"), HasSubstr("line 1: a vertex needs 3 values"));
  EXPECT_THAT(readObjError(folder, "v 0 0 0\nv 1 0 0\nf 1 2\n"),
              HasSubstr("line 3: face 0 has 2 vertices; a face needs at least 3"));
  EXPECT_THAT(readObjError(folder, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/a\n"),
              HasSubstr("line 4: cannot parse 'a' as a texture coordinate index"));
  EXPECT_THAT(readObjError(folder, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/1/1/1\n"),
              HasSubstr("line 4: cannot parse the face corner '3/1/1/1'"));
  EXPECT_THAT(readObjError(folder, "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n"),
              HasSubstr("vertex 2 has a non-finite coordinate"));
  EXPECT_THAT(readObjError(folder, "# nothing\n"), HasSubstr("has no vertices"));
}

}  // namespace
}  // namespace humanfit
