// OFF and XYZ reading and writing: variants, comments, polygons, round trips, errors.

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

std::string readError(const TemporaryDirectory& folder, const std::string& name, const std::string& text) {
  return testing::pointCloudReadError(folder, name, text);
}

TEST(OffRead, CommentsPolygonsAndFaceColours) {
  TemporaryDirectory folder;
  const std::string path = folder.file("square.off");
  writeFileBytes(path,
                 "OFF\n"
                 "# a square and a triangle\n"
                 "5 2 0\n"
                 "\n"
                 "0 0 0\n"
                 "1 0 0  # trailing comment\n"
                 "1 1 0\n"
                 "0 1 0\n"
                 "0.5 2 0\n"
                 "4 0 1 2 3\n"
                 "3 3 2 4 255 0 0\n");
  EXPECT_TRUE(fileHasFaces(path));
  const TriangleMesh mesh = readMesh(path);
  Triangles expected(3, 3);
  expected << 0, 1, 2, 0, 2, 3, 3, 2, 4;
  EXPECT_EQ(mesh.faces, expected);
  EXPECT_EQ(mesh.vertices.row(4), Eigen::RowVector3d(0.5, 2, 0));
  EXPECT_FALSE(mesh.hasNormals());
  EXPECT_FALSE(mesh.hasColors());
}

TEST(OffRead, CountsOnTheHeaderLineAndColourVariants) {
  TemporaryDirectory folder;
  const std::string path = folder.file("colours.off");
  writeFileBytes(path, "COFF 3 1 0\n0 0 0 255 0 10 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2\n");
  const TriangleMesh bytes = readMesh(path);
  ASSERT_TRUE(bytes.hasColors());
  EXPECT_EQ(bytes.colors.row(0).cast<int>(), Eigen::RowVector3i(255, 0, 10));
  writeFileBytes(path, "COFF\n3 1 0\n0 0 0 1 0 0.5\n1 0 0 0 1 0\n0 1 0 0 0 1\n3 0 1 2\n");
  EXPECT_EQ(readMesh(path).colors.row(0).cast<int>(), Eigen::RowVector3i(255, 0, 128));
  writeFileBytes(path, "NOFF\n3 1\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0.6 0.8 0\n3 0 1 2\n");
  const TriangleMesh normals = readMesh(path);
  ASSERT_TRUE(normals.hasNormals());
  EXPECT_EQ(normals.normals.row(2), Eigen::RowVector3d(0.6, 0.8, 0));
}

// Exact round trips of meshes and point clouds: mesh_io_round_trip_test.cpp.

TEST(OffWrite, HeaderKeywordNamesTheVertexData) {
  TemporaryDirectory folder;
  const TriangleMesh mesh = sampleMesh();
  const std::string path = folder.file("mesh.off");
  writeMesh(mesh, path);
  EXPECT_EQ(testing::readFileBytes(path).substr(0, 6), "CNOFF\n");

  TriangleMesh plain = mesh;
  plain.normals.resize(0, 3);
  plain.colors.resize(0, 3);
  writeMesh(plain, path);
  EXPECT_EQ(testing::readFileBytes(path).substr(0, 4), "OFF\n");
  EXPECT_EQ(readMesh(path).vertices, mesh.vertices);
}

TEST(OffReadErrors, HeaderCountsAndIndices) {
  TemporaryDirectory folder;
  EXPECT_THAT(readError(folder, "a.off", "PLY\n3 1 0\n"),
              HasSubstr("line 1: not an OFF file: expected the header 'OFF'"));
  EXPECT_THAT(readError(folder, "a.off", "4OFF\n3 1 0\n"), HasSubstr("the OFF variant '4OFF' is not supported"));
  EXPECT_THAT(readError(folder, "a.off", "OFF\n3 x 0\n"), HasSubstr("line 2: expected the counts"));
  EXPECT_THAT(readError(folder, "a.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n"), HasSubstr("ended after 2 of 4 vertices"));
  EXPECT_THAT(readError(folder, "a.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
              HasSubstr("ended after 1 of 2 faces"));
  EXPECT_THAT(readError(folder, "a.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n"),
              HasSubstr("line 7: extra data after the 3 vertices and 1 faces the header declares"));
  EXPECT_THAT(readError(folder, "a.off", "OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n"),
              HasSubstr("line 4: vertex 1 has 2 values, expected 3"));
  EXPECT_THAT(readError(folder, "a.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 y\n3 0 1 2\n"),
              HasSubstr("line 5: cannot parse 'y' as a number"));
  EXPECT_THAT(readError(folder, "a.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"),
              HasSubstr("line 6: face 0 refers to vertex 3 but there are 3 vertices"));
  EXPECT_THAT(readError(folder, "a.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n"),
              HasSubstr("line 6: face 0 has 2 vertices; a face needs at least 3"));
  EXPECT_THAT(readError(folder, "a.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n"),
              HasSubstr("line 6: face 0 declares 3 vertices but has 2 values after the count"));
  EXPECT_THAT(readError(folder, "a.off", "OFF\n3 0 0\n0 0 0\n1 nan 0\n0 1 0\n"),
              HasSubstr("vertex 1 has a non-finite coordinate"));
  EXPECT_THAT(readError(folder, "a.off", "OFF\n0 0 0\n"), HasSubstr("has no vertices"));
  EXPECT_THAT(readError(folder, "a.off", "OFF\n2000000000 1 0\n0 0 0\n"),
              HasSubstr("line 2: the header declares 2000000000 vertices but the file has only"));
}

TEST(XyzRead, WithAndWithoutNormals) {
  TemporaryDirectory folder;
  const std::string path = folder.file("points.xyz");
  writeFileBytes(path, "# scanner export\n0 0 0\n\n1 2 3   # a comment\n-1.5e-3\t4 5\n");
  const PointCloud plain = readPointCloud(path);
  ASSERT_EQ(plain.numPoints(), 3);
  EXPECT_EQ(plain.points.row(2), Eigen::RowVector3d(-1.5e-3, 4, 5));
  EXPECT_FALSE(plain.hasNormals());
  EXPECT_FALSE(fileHasFaces(path));

  writeFileBytes(path, "0 0 0 0 0 1\r\n1 2 3 0 1 0\r\n");
  const PointCloud with_normals = readPointCloud(path);
  ASSERT_TRUE(with_normals.hasNormals());
  EXPECT_EQ(with_normals.normals.row(1), Eigen::RowVector3d(0, 1, 0));
}

TEST(XyzReadErrors, InconsistentLinesAndBadNumbers) {
  TemporaryDirectory folder;
  EXPECT_THAT(readError(folder, "a.xyz", "0 0 0\n1 2 3 0 0 1\n"),
              HasSubstr("line 2: expected 3 values as on line 1, found 6"));
  EXPECT_THAT(readError(folder, "a.xyz", "0 0\n"), HasSubstr("line 1: expected 3 values (x y z) or 6"));
  EXPECT_THAT(readError(folder, "a.xyz", "0 0 0\n1 2,5 3\n"), HasSubstr("line 2: cannot parse '2,5' as a number"));
  EXPECT_THAT(readError(folder, "a.xyz", "0 0 0 0 nan 1\n"), HasSubstr("vertex 0 has a non-finite normal"));
  EXPECT_THAT(readError(folder, "a.xyz", "# empty\n"), HasSubstr("has no vertices"));
}

}  // namespace
}  // namespace humanfit
