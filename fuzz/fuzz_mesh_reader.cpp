// libFuzzer harness of the mesh readers for the format of HUMANFIT_FUZZ_EXTENSION (".ply",
// ".obj", ".off", ".xyz", ".stl", ".gltf"): each input is written to a file with that
// extension and read with readPointCloud, faces included. Reading may fail only with
// humanfit::Error; anything else (a crash, another exception, a sanitizer report) is a finding.

#include <cstddef>
#include <cstdint>

#include "fuzz_input_file.h"
#include "humanfit/core/error.h"
#include "humanfit/core/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = humanfit::fuzz::writeInputFile(data, size, HUMANFIT_FUZZ_EXTENSION);
  try {
    humanfit::Triangles faces;
    const humanfit::PointCloud cloud = humanfit::readPointCloud(path, faces);
    for (Eigen::Index f = 0; f < faces.rows(); ++f) {
      for (int corner = 0; corner < 3; ++corner) {
        if (faces(f, corner) < 0 || faces(f, corner) >= cloud.numPoints()) __builtin_trap();
      }
    }
    if (cloud.hasNormals() && cloud.normals.rows() != cloud.numPoints()) __builtin_trap();
  } catch (const humanfit::Error&) {
  }
  return 0;
}
