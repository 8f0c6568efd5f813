// libFuzzer harness of body parameter files (params.json of `humanfit fit`, the simulated
// scan's truth, `register --initial`: readJsonFile then bodyParametersFromJson) against a
// small model. Reading may fail only with humanfit::Error.

#include <cstddef>
#include <cstdint>

#include "fit_config.h"
#include "fuzz_input_file.h"
#include "fuzz_model_fixture.h"
#include "humanfit/bodymodel/pose_io.h"
#include "humanfit/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = humanfit::fuzz::writeInputFile(data, size, ".json");
  try {
    humanfit::bodyParametersFromJson(humanfit::fuzz::fuzzModel(), humanfit::cli::readJsonFile(path), path);
  } catch (const humanfit::Error&) {
  }
  return 0;
}
