// libFuzzer harness of the mesh readers for the format of HUMANFIT_FUZZ_EXTENSION (".stl",
// ".gltf"): each input is written to a file of this process with that extension and read
// with readPointCloud, faces included. Reading may fail only with humanfit::Error; anything
// else (a crash, another exception, a sanitizer report) is a finding.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "humanfit/core/error.h"
#include "humanfit/core/mesh_io.h"

namespace {

const std::string& inputPath() {
  static const std::string path = (std::filesystem::temp_directory_path() /
                                   ("humanfit_fuzz_" + std::to_string(::getpid()) + HUMANFIT_FUZZ_EXTENSION))
                                      .string();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = inputPath();
  {
    std::ofstream file(path, std::ios::binary | std::ios::trunc);
    file.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    humanfit::Triangles faces;
    const humanfit::PointCloud cloud = humanfit::readPointCloud(path, faces);
    for (Eigen::Index f = 0; f < faces.rows(); ++f) {
      for (int corner = 0; corner < 3; ++corner) {
        if (faces(f, corner) < 0 || faces(f, corner) >= cloud.numPoints()) __builtin_trap();
      }
    }
  } catch (const humanfit::Error&) {
  }
  return 0;
}
