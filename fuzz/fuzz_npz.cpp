// libFuzzer harness of the .npz reader (readNpz: the zip archive and each .npy member):
// each input is written to a .npz file and read. Reading may fail only with humanfit::Error.

#include <cstddef>
#include <cstdint>

#include "fuzz_input_file.h"
#include "humanfit/core/error.h"
#include "humanfit/core/npz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = humanfit::fuzz::writeInputFile(data, size, ".npz");
  try {
    for (const auto& [name, array] : humanfit::readNpz(path)) {
      const std::size_t values = array.isString() ? array.strings.size() : array.numbers.size();
      if (values != array.size()) __builtin_trap();
    }
  } catch (const humanfit::Error&) {
  }
  return 0;
}
