// Writers refuse invalid input with a clear error and create nothing; writes are atomic.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

#include "humanfit/core/atomic_file.h"
#include "humanfit/core/mesh_io.h"
#include "mesh_io_test_helpers.h"

namespace humanfit {
namespace {

using ::testing::ElementsAre;
using testing::errorMessage;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using testing::sampleMesh;
using testing::TemporaryDirectory;

TEST(MeshWriteErrors, InvalidMeshesCreateNoFile) {
  TemporaryDirectory folder;
  const std::string path = folder.file("mesh.ply");

  TriangleMesh non_finite = sampleMesh();
  non_finite.vertices(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(errorMessage([&] { writeMesh(non_finite, path); }),
              HasSubstr("cannot write '" + path + "': vertex 3 has a non-finite coordinate"));

  TriangleMesh bad_normal = sampleMesh();
  bad_normal.normals(1, 0) = std::numeric_limits<double>::infinity();
  EXPECT_THAT(errorMessage([&] { writeMesh(bad_normal, path); }), HasSubstr("vertex 1 has a non-finite normal"));

  TriangleMesh bad_face = sampleMesh();
  bad_face.faces(2, 1) = 5;
  EXPECT_THAT(errorMessage([&] { writeMesh(bad_face, folder.file("mesh.obj")); }),
              HasSubstr("face 2 refers to vertex 5 but there are 5 vertices"));

  TriangleMesh short_normals = sampleMesh();
  short_normals.normals.conservativeResize(3, 3);
  EXPECT_THAT(errorMessage([&] { writeMesh(short_normals, folder.file("mesh.off")); }),
              HasSubstr("there are 3 normals for 5 vertices"));

  TriangleMesh no_faces = sampleMesh();
  no_faces.faces.resize(0, 3);
  EXPECT_THAT(errorMessage([&] { writeMesh(no_faces, path); }),
              HasSubstr("the mesh has no faces; write it as a point cloud"));
  EXPECT_THAT(errorMessage([&] { writeMesh(TriangleMesh{}, path); }), HasSubstr("there are no vertices"));

  TriangleMesh huge = sampleMesh();
  huge.vertices(0, 0) = 1e300;
  EXPECT_THAT(errorMessage([&] { writeMesh(huge, path); }), HasSubstr("too large for a PLY float"));
  MeshWriteOptions double_precision;
  double_precision.ply_value_type = PlyValueType::Float64;
  EXPECT_THAT(folder.fileNames(), IsEmpty());  // nothing created, no temporary left behind

  writeMesh(huge, path, double_precision);
  EXPECT_EQ(readMesh(path).vertices(0, 0), 1e300);
}

TEST(MeshWriteErrors, InvalidPointCloudsAndExtensions) {
  TemporaryDirectory folder;
  PointCloud cloud;
  cloud.points = sampleMesh().vertices;
  cloud.scalars["confidence"] = Eigen::VectorXd::Zero(4);
  EXPECT_THAT(errorMessage([&] { writePointCloud(cloud, folder.file("cloud.ply")); }),
              HasSubstr("scalar 'confidence' has 4 values for 5 points"));
  cloud.scalars.clear();
  cloud.scalars["two words"] = Eigen::VectorXd::Zero(5);
  EXPECT_THAT(errorMessage([&] { writePointCloud(cloud, folder.file("cloud.ply")); }),
              HasSubstr("scalar name 'two words' is empty or has white space"));
  cloud.scalars.clear();
  cloud.scalars["red"] = Eigen::VectorXd::Zero(5);
  EXPECT_THAT(errorMessage([&] { writePointCloud(cloud, folder.file("cloud.ply")); }),
              HasSubstr("scalar name 'red' clashes with a standard vertex property"));
  cloud.scalars.clear();
  EXPECT_THAT(errorMessage([&] { writePointCloud(cloud, folder.file("cloud.las")); }),
              HasSubstr("cannot write a point cloud to '" + folder.file("cloud.las") + "': unknown extension '.las'"));
  EXPECT_THAT(errorMessage([&] { writeMesh(sampleMesh(), folder.file("mesh.xyz")); }),
              HasSubstr(".xyz files hold point clouds"));
  EXPECT_THAT(errorMessage([&] { writePointCloud(PointCloud{}, folder.file("cloud.xyz")); }),
              HasSubstr("there are no points"));
  EXPECT_THAT(folder.fileNames(), IsEmpty());
  EXPECT_THAT(errorMessage([&] { writePointCloud(cloud, folder.file("missing/cloud.ply")); }),
              HasSubstr("cannot write '" + folder.file("missing/cloud.ply") + "'"));
}

TEST(MeshWrite, FailedWriteKeepsThePreviousFile) {
  TemporaryDirectory folder;
  const std::string path = folder.file("mesh.obj");
  writeMesh(sampleMesh(), path);
  const std::string before = testing::readFileBytes(path);
  TriangleMesh huge_ply = sampleMesh();
  huge_ply.vertices(2, 2) = -1e200;  // fails while writing the float PLY body
  const std::string ply_path = folder.file("mesh.ply");
  writeMesh(sampleMesh(), ply_path);
  const std::string ply_before = testing::readFileBytes(ply_path);
  EXPECT_THAT(errorMessage([&] { writeMesh(huge_ply, ply_path); }), HasSubstr("a coordinate of vertex 2 is"));
  EXPECT_EQ(testing::readFileBytes(ply_path), ply_before);
  EXPECT_EQ(testing::readFileBytes(path), before);
  EXPECT_THAT(folder.fileNames(), ElementsAre("mesh.obj", "mesh.ply"));
}

TEST(AtomicFile, WritesReplacesAndCleansUpOnFailure) {
  TemporaryDirectory folder;
  const std::string path = folder.file("notes.txt");
  writeFileAtomically(path, [](std::ostream& stream) { stream << "first"; });
  EXPECT_EQ(testing::readFileBytes(path), "first");
  writeFileAtomically(path, [](std::ostream& stream) { stream << "second"; });
  EXPECT_EQ(testing::readFileBytes(path), "second");

  EXPECT_THROW(writeFileAtomically(path,
                                   [](std::ostream& stream) {
                                     stream << "half";
                                     throw std::runtime_error("interrupted");
                                   }),
               std::runtime_error);
  EXPECT_EQ(testing::readFileBytes(path), "second");
  EXPECT_THAT(folder.fileNames(), ElementsAre("notes.txt"));

  EXPECT_THAT(errorMessage([&] {
                writeFileAtomically(folder.file("no/such/folder/notes.txt"),
                                    [](std::ostream& stream) { stream << "x"; });
              }),
              HasSubstr("cannot create the temporary file"));
}

}  // namespace
}  // namespace humanfit
