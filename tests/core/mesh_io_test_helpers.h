#pragma once
// Shared helpers of the mesh I/O tests: the test_support helpers they all use (temporary
// folder, error message, file contents, byte builder for binary PLY bodies) and a sample mesh.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "humanfit/core/mesh.h"
#include "humanfit/core/mesh_io.h"
#include "test_support/byte_builder.h"
#include "test_support/error_message.h"
#include "test_support/file_contents.h"
#include "test_support/temporary_directory.h"

namespace humanfit::testing {

// Writes `contents` to the file `name` in `folder` and returns the message of the
// humanfit::Error that reading it as a mesh (or as a point cloud) throws.
inline std::string meshReadError(const TemporaryDirectory& folder, const std::string& name,
                                 const std::string& contents) {
  const std::string path = folder.file(name);
  writeFileBytes(path, contents);
  return errorMessage([&] { readMesh(path); });
}
inline std::string pointCloudReadError(const TemporaryDirectory& folder, const std::string& name,
                                       const std::string& contents) {
  const std::string path = folder.file(name);
  writeFileBytes(path, contents);
  return errorMessage([&] { readPointCloud(path); });
}

// A small mesh: 5 vertices with values that floats cannot hold exactly, one quad split in two
// triangles plus two triangles, normals and colours.
inline TriangleMesh sampleMesh() {
  TriangleMesh mesh;
  mesh.vertices.resize(5, 3);
  mesh.vertices << 0.1, 0.2, 0.3,             //
      1.0 / 3.0, -2.5e-7, 1e5 + 0.123456789,  //
      -1.75, 2.0 / 7.0, 0.0,                  //
      3.14159265358979, -0.0000123, 42.0,     //
      -0.5, 0.5, 1.0 / 9.0;
  mesh.faces.resize(4, 3);
  mesh.faces << 0, 1, 2, 0, 2, 3, 1, 3, 4, 4, 3, 2;
  mesh.normals.resize(5, 3);
  mesh.normals << 0, 0, 1, 0.6, 0.8, 0, -1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0, 1, 0, 0, 0, -1, 0;
  mesh.colors.resize(5, 3);
  mesh.colors << 255, 0, 0, 0, 255, 0, 0, 0, 255, 12, 34, 56, 200, 100, 1;
  return mesh;
}

// `points` rounded to floats, which is what a float PLY file holds.
inline Points roundedToFloat(const Points& points) { return points.cast<float>().cast<double>(); }

}  // namespace humanfit::testing
