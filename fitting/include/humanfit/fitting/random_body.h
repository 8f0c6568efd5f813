#pragma once
// Random plausible bodies for tests, benchmarks and `humanfit simulate --random-pose`.
//
// randomPlausibleBody draws, from a std::mt19937_64 seeded with `seed`:
//   shape        the first num_shape betas ~ N(0, shape_standard_deviation^2), each
//                clipped to [-shape_clip, shape_clip] (betas are in population standard
//                deviations, so 0.8 and 2 give ordinary, never extreme bodies); the rest 0
//   pose         every non-root joint's axis-angle values ~ N(0, (pose_scale sigma)^2),
//                sigma the per-value standard deviations of defaultPosePrior(model), then
//                clamped into defaultJointLimits(model) (the box is in each joint's frame:
//                p <- F clamp(F^T p, lower, upper))
//   root         a rotation about the up axis (+Y) by an angle uniform in [0, 2 pi) when
//                random_heading is set (else none)
//   fingers      when finger_standard_deviation > 0: the finger and thumb joints' values
//                (names starting thumb_, index_, middle_, ring_, pinky_) ~
//                N(0, finger_standard_deviation^2) instead, clamped likewise, from a
//                generator of their own (the rest of the body does not change)
//   translation  zero; scale 1
// Deterministic for a seed on one platform (libstdc++'s distributions).

#include <cstdint>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/forward.h"

namespace humanfit {

struct RandomBodyOptions {
  int num_shape = 10;  // betas drawn (at most the model's; the rest stay 0)
  double shape_standard_deviation = 0.8;
  double shape_clip = 2.0;
  double pose_scale = 0.5;               // times the pose prior's standard deviations
  bool random_heading = true;            // uniform rotation about +Y
  double finger_standard_deviation = 0;  // radians; 0: the fingers as every other joint
};

// Checks num_shape >= 0 and the standard deviations, shape_clip and pose_scale finite and
// >= 0; throws humanfit::Error naming the field. randomPlausibleBody calls it.
void validateRandomBodyOptions(const RandomBodyOptions& options);

// Throws humanfit::Error on negative or non-finite options.
BodyParameters randomPlausibleBody(const BodyModel& model, uint64_t seed, const RandomBodyOptions& options = {});

}  // namespace humanfit
