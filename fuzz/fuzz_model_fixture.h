#pragma once
// The body model the JSON-input harnesses read against: a small random but valid model
// (tests/test_support/random_body_model.h) with four joints named joint_0..joint_3 (joint_1
// is "thïgh_l") and 50 vertices, built once per process.

#include "humanfit/bodymodel/body_model.h"
#include "test_support/random_body_model.h"

namespace humanfit::fuzz {

inline const BodyModel& fuzzModel() {
  static const BodyModel model = humanfit::testing::randomModel({-1, 0, 1, 0});
  return model;
}

}  // namespace humanfit::fuzz
