// libFuzzer harness of `humanfit register --config FILE.json` (readJsonFile then
// applyRegistrationConfig into RegistrationOptions). Reading may fail only with humanfit::Error.

#include <cstddef>
#include <cstdint>

#include "fit_config.h"
#include "fuzz_input_file.h"
#include "humanfit/core/error.h"
#include "register_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = humanfit::fuzz::writeInputFile(data, size, ".json");
  try {
    humanfit::RegistrationOptions options;
    humanfit::cli::applyRegistrationConfig(humanfit::cli::readJsonFile(path), path, options);
  } catch (const humanfit::Error&) {
  }
  return 0;
}
