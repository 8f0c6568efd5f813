// libFuzzer harness of the .npy decoder (decodeNpy, the reader of every .npz member): each
// input is one .npy file's bytes. Decoding may fail only with humanfit::Error, and a decoded
// array must hold as many values as its shape says.

#include <cstddef>
#include <cstdint>
#include <string>

#include "humanfit/core/error.h"
#include "humanfit/core/npz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const humanfit::NpyArray array =
        humanfit::decodeNpy(std::string(reinterpret_cast<const char*>(data), size), "fuzz.npy");
    const std::size_t values = array.isString() ? array.strings.size() : array.numbers.size();
    if (values != array.size()) __builtin_trap();
  } catch (const humanfit::Error&) {
  }
  return 0;
}
