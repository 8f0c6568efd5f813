// libFuzzer harness of `humanfit fit --config FILE.json` (readFitConfig): each input is
// written to a .json file and read into FitOptions. Reading may fail only with humanfit::Error.

#include <cstddef>
#include <cstdint>

#include "fit_config.h"
#include "fuzz_input_file.h"
#include "humanfit/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = humanfit::fuzz::writeInputFile(data, size, ".json");
  try {
    humanfit::cli::readFitConfig(path);
  } catch (const humanfit::Error&) {
  }
  return 0;
}
