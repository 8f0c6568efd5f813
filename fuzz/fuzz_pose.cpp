// libFuzzer harness of pose files (readPoseJson: {joint name: [x, y, z] axis-angle}) against
// a small model: each input is written to a .json file and read. Reading may fail only with
// humanfit::Error, and a pose read has 3 values per joint.

#include <cstddef>
#include <cstdint>

#include "fuzz_input_file.h"
#include "fuzz_model_fixture.h"
#include "humanfit/bodymodel/pose_io.h"
#include "humanfit/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = humanfit::fuzz::writeInputFile(data, size, ".json");
  const humanfit::BodyModel& model = humanfit::fuzz::fuzzModel();
  try {
    if (humanfit::readPoseJson(model, path).size() != 3 * model.numJoints()) __builtin_trap();
  } catch (const humanfit::Error&) {
  }
  return 0;
}
