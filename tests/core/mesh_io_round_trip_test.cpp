// Exact round trips through the text formats, one table for all of them: doubles are written
// as their shortest round-trip text, so what is read back equals what was written bit for bit.
// (PLY, whose float variants round, has its own round-trip table in mesh_io_ply_test.cpp.)

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "humanfit/core/mesh_io.h"
#include "mesh_io_test_helpers.h"

namespace humanfit {
namespace {

using testing::sampleMesh;
using testing::TemporaryDirectory;

// The file extension of each case, with its dot; the case is named after it without.
std::string extensionName(const ::testing::TestParamInfo<const char*>& info) { return info.param + 1; }

class TextMeshRoundTrip : public ::testing::TestWithParam<const char*> {};
class TextPointCloudRoundTrip : public ::testing::TestWithParam<const char*> {};

TEST_P(TextMeshRoundTrip, KeepsDoublesExactlyWithNormalsAndColours) {
  TemporaryDirectory folder;
  const TriangleMesh mesh = sampleMesh();
  const std::string path = folder.file(std::string("mesh") + GetParam());
  writeMesh(mesh, path);
  EXPECT_TRUE(fileHasFaces(path));
  const TriangleMesh read = readMesh(path);
  EXPECT_EQ(read.vertices, mesh.vertices);
  EXPECT_EQ(read.normals, mesh.normals);
  EXPECT_EQ(read.colors, mesh.colors);
  EXPECT_EQ(read.faces, mesh.faces);
}

INSTANTIATE_TEST_SUITE_P(ObjAndOff, TextMeshRoundTrip, ::testing::Values(".obj", ".off"), extensionName);

TEST_P(TextPointCloudRoundTrip, KeepsDoublesExactlyWithAndWithoutNormals) {
  TemporaryDirectory folder;
  PointCloud cloud;
  cloud.points = sampleMesh().vertices;
  const std::string path = folder.file(std::string("cloud") + GetParam());
  writePointCloud(cloud, path);
  EXPECT_FALSE(fileHasFaces(path));
  const PointCloud plain = readPointCloud(path);
  EXPECT_EQ(plain.points, cloud.points);
  EXPECT_FALSE(plain.hasNormals());

  cloud.normals = sampleMesh().normals;  // OBJ: one vn per v, no faces to assign them
  writePointCloud(cloud, path);
  EXPECT_FALSE(fileHasFaces(path));
  const PointCloud read = readPointCloud(path);
  EXPECT_EQ(read.points, cloud.points);
  EXPECT_EQ(read.normals, cloud.normals);
}

INSTANTIATE_TEST_SUITE_P(ObjOffAndXyz, TextPointCloudRoundTrip, ::testing::Values(".obj", ".off", ".xyz"),
                         extensionName);

}  // namespace
}  // namespace humanfit
