// End-to-end tests of the commands that take a scan, on formats read through Assimp: the
// units line, the welded mesh reaching the command, the refusal of a file without faces
// where a mesh is needed, and the formats listed by --help.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>

#include "humanfit/core/mesh_io.h"
#include "cli_test_fixture.h"
#include "run_command.h"
#include "test_support/byte_builder.h"
#include "test_support/file_contents.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

constexpr int kRings = 10;    // latitude bands
constexpr int kSectors = 20;  // longitude steps

// The corner of `ring` and `sector`, the same floats for sector kSectors as for sector 0 and
// for every sector at a pole.
Eigen::Vector3f spherePoint(int ring, int sector) {
  if (ring == 0 || ring == kRings) return Eigen::Vector3f(0, ring == 0 ? 1 : -1, 0);
  const double polar = M_PI * ring / kRings, azimuth = 2 * M_PI * (sector % kSectors) / kSectors;
  return Eigen::Vector3d(std::sin(polar) * std::cos(azimuth), std::cos(polar), std::sin(polar) * std::sin(azimuth))
      .cast<float>();
}

// A unit sphere as a binary STL file: 360 triangles, 3 corners each, 182 distinct corners.
std::string sphereStl() {
  std::vector<std::array<Eigen::Vector3f, 3>> triangles;
  for (int ring = 0; ring < kRings; ++ring) {
    for (int sector = 0; sector < kSectors; ++sector) {
      const Eigen::Vector3f a = spherePoint(ring, sector), b = spherePoint(ring, sector + 1),
                            c = spherePoint(ring + 1, sector), d = spherePoint(ring + 1, sector + 1);
      if (ring > 0) triangles.push_back({a, b, c});
      if (ring + 1 < kRings) triangles.push_back({b, d, c});
    }
  }
  testing::ByteBuilder bytes(false);
  for (int k = 0; k < 80; ++k) bytes.put<char>(' ');
  bytes.put<std::uint32_t>(triangles.size());
  for (const auto& triangle : triangles) {
    const Eigen::Vector3f normal = (triangle[1] - triangle[0]).cross(triangle[2] - triangle[0]).normalized();
    for (int axis = 0; axis < 3; ++axis) bytes.put(normal[axis]);
    for (const Eigen::Vector3f& corner : triangle) {
      for (int axis = 0; axis < 3; ++axis) bytes.put(corner[axis]);
    }
    bytes.put<std::uint16_t>(0);
  }
  return bytes.bytes();
}

class ScanFormatsCliTest : public CliTestFixture {
 protected:
  static std::string cli() { return std::string("'") + HUMANFIT_TEST_CLI + "' "; }
};

TEST_F(ScanFormatsCliTest, NormalsReadsAnStlScanWelded) {
  testing::writeFileBytes(path("sphere.stl"), sphereStl());
  // 360 triangles' 1080 corners weld into 9 rings of 20 vertices and the two poles.
  const CommandResult result = run(cli() + "normals " + path("sphere.stl") + " -o " + path("out.ply") + " --k 8");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr(path("sphere.stl") + ": STL states no unit: coordinates taken as metres\n"));
  const PointCloud written = readPointCloud(path("out.ply"));
  ASSERT_EQ(written.numPoints(), 182);
  EXPECT_LT((written.points.rowwise().norm().array() - 1).abs().maxCoeff(), 1e-6);
  ASSERT_TRUE(written.hasNormals());
  EXPECT_GT(written.normals.cwiseProduct(written.points).rowwise().sum().minCoeff(), 0.9);
}

TEST_F(ScanFormatsCliTest, SpectrumRefusesAGltfWithoutTriangles) {
  // Three points (mode 0), positions in a base64 buffer: (0,0,0), (1,0,0), (0,1,0).
  writeText("points.gltf",
            R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 0}]}],
  "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
  "bufferViews": [{"buffer": 0, "byteLength": 36}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}]})");
  const CommandResult result = run(cli() + "spectrum " + path("points.gltf") + " -k 3 -o " + path("spectrum.npz"));
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.output, HasSubstr(path("points.gltf") + ": glTF: metres and +Y up by definition\n"));
  EXPECT_THAT(result.output, HasSubstr("error: " + path("points.gltf") +
                                       ": has no faces; point-cloud spectra are not implemented yet"));
}

TEST_F(ScanFormatsCliTest, HelpOfEveryCommandTakingAScanListsTheFormats) {
  for (const char* command : {"fit", "register", "normals", "spectrum", "match"}) {
    const CommandResult result = run(cli() + command + " --help");
    ASSERT_EQ(result.exit_code, 0) << command;
    EXPECT_THAT(result.output, HasSubstr(".stl, .gltf, .glb, .fbx, .3mf, .dae")) << command;
  }
}

}  // namespace
}  // namespace humanfit
