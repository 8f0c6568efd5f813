// libFuzzer harness of the BVH reader (parseBvh, what readBvh runs on a file's text): each
// input is one file's text, parsed and, when it parses, posed at its first frame and at
// rest. Both may fail only with humanfit::Error.

#include <cstddef>
#include <cstdint>
#include <string>

#include "humanfit/bodymodel/bvh.h"
#include "humanfit/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const humanfit::BvhMotion motion =
        humanfit::parseBvh(std::string(reinterpret_cast<const char*>(data), size), "fuzz.bvh");
    humanfit::bvhRestPose(motion);
    if (motion.numFrames() > 0) humanfit::bvhForwardKinematics(motion, 0);
  } catch (const humanfit::Error&) {
  }
  return 0;
}
