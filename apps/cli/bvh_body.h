#pragma once
// The --bvh FILE [--frame N] [--joint-map MAP] options that `model pose` and `simulate`
// share, and the retargeted body they give.

#include <CLI/CLI.hpp>
#include <ostream>
#include <string>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/retarget.h"

namespace humanfit::cli {

struct BvhBodyArguments {
  std::string bvh;        // empty: not given
  int frame = 0;          // 0-based
  std::string joint_map;  // empty: the built-in map the BVH's joint names call for
};

// Adds --bvh, --frame and --joint-map to `command`; returns the --bvh option (for excludes).
CLI::Option* addBvhBodyOptions(CLI::App& command, BvhBodyArguments& arguments);

// One line on what retargeting did: the map, the mean and largest joint distance to the
// BVH's skeleton, the joints the BVH bent past the model's limits.
std::string retargetSummary(const BvhRetargeter& retargeter, const RetargetedFrame& frame);

// The body of frame arguments.frame of the BVH, retargeted onto `model`; the summary line
// goes to `out`. Throws humanfit::Error for a bad file, map or frame.
BodyParameters bodyFromBvh(const BodyModel& model, const BvhBodyArguments& arguments, std::ostream& out);

}  // namespace humanfit::cli
