// libFuzzer harness of body model loading (loadBodyModel: an SMPL-layout .npz checked by
// validateBodyModel): each input is written to a .npz file and loaded. Loading may fail
// only with humanfit::Error.

#include <cstddef>
#include <cstdint>

#include "fuzz_input_file.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = humanfit::fuzz::writeInputFile(data, size, ".npz");
  try {
    humanfit::loadBodyModel(path);
  } catch (const humanfit::Error&) {
  }
  return 0;
}
