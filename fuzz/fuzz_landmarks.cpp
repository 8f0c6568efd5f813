// libFuzzer harness of landmark files (`fit --landmarks`, `register --landmarks`:
// readLandmarks, {"vertex index": [x, y, z]}) against a small model. Reading may fail only
// with humanfit::Error, and every landmark read names a model vertex.

#include <cstddef>
#include <cstdint>

#include "fit_config.h"
#include "fuzz_input_file.h"
#include "fuzz_model_fixture.h"
#include "humanfit/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = humanfit::fuzz::writeInputFile(data, size, ".json");
  const humanfit::BodyModel& model = humanfit::fuzz::fuzzModel();
  try {
    for (const auto& [vertex, position] : humanfit::cli::readLandmarks(path, model)) {
      if (vertex < 0 || vertex >= model.numVertices()) __builtin_trap();
    }
  } catch (const humanfit::Error&) {
  }
  return 0;
}
