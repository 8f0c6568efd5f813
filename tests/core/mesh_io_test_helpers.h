#pragma once
// Shared helpers of the mesh I/O tests: a temporary folder removed at the end of the test,
// file writers for hand-made inputs, a byte builder for binary PLY bodies, and a sample mesh.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "humanfit/core/error.h"
#include "humanfit/core/mesh.h"

namespace humanfit::testing {

// A fresh folder under the system's temporary folder, removed with its content on destruction.
class TemporaryDirectory {
 public:
  TemporaryDirectory() {
    static std::atomic<int> counter{0};
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    path_ = std::filesystem::temp_directory_path() /
            ("humanfit_mesh_io_test_" + std::to_string(stamp) + "_" + std::to_string(counter++));
    std::filesystem::create_directories(path_);
  }
  ~TemporaryDirectory() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TemporaryDirectory(const TemporaryDirectory&) = delete;
  TemporaryDirectory& operator=(const TemporaryDirectory&) = delete;

  // The path of `name` inside the folder.
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  // The names of the files in the folder, sorted.
  std::vector<std::string> fileNames() const {
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(path_)) names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }

 private:
  std::filesystem::path path_;
};

inline void writeTextFile(const std::string& path, const std::string& text) {
  std::ofstream stream(path, std::ios::binary);
  stream << text;
}

inline std::string readTextFile(const std::string& path) {
  std::ifstream stream(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(stream), std::istreambuf_iterator<char>());
}

// The message of the humanfit::Error that `action` throws, or a note that it threw none.
inline std::string errorMessage(const std::function<void()>& action) {
  try {
    action();
  } catch (const Error& error) {
    return error.what();
  }
  return "<no humanfit::Error was thrown>";
}

// Appends values in little- or big-endian byte order, to build binary PLY bodies by hand.
class ByteBuilder {
 public:
  explicit ByteBuilder(bool big_endian) : big_endian_(big_endian) {}
  template <typename T>
  ByteBuilder& put(T value) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    const std::uint16_t one = 1;
    const bool host_little = *reinterpret_cast<const unsigned char*>(&one) == 1;
    if (big_endian_ == host_little) std::reverse(bytes, bytes + sizeof(T));
    bytes_.append(bytes, sizeof(T));
    return *this;
  }
  const std::string& bytes() const { return bytes_; }

 private:
  bool big_endian_;
  std::string bytes_;
};

// A small mesh: 5 vertices with values that floats cannot hold exactly, one quad split in two
// triangles plus two triangles, normals and colours.
inline TriangleMesh sampleMesh() {
  TriangleMesh mesh;
  mesh.vertices.resize(5, 3);
  mesh.vertices << 0.1, 0.2, 0.3,  //
      1.0 / 3.0, -2.5e-7, 1e5 + 0.123456789,  //
      -1.75, 2.0 / 7.0, 0.0,  //
      3.14159265358979, -0.0000123, 42.0,  //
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
