#include "bvh_body.h"

#include <cstdio>

#include "humanfit/bodymodel/bvh.h"
#include "humanfit/core/error.h"

namespace humanfit::cli {

CLI::Option* addBvhBodyOptions(CLI::App& command, BvhBodyArguments& arguments) {
  CLI::Option* bvh = command
                         .add_option("--bvh", arguments.bvh,
                                     "Pose (and shape) from a BVH motion-capture file, retargeted onto the model: "
                                     "MakeHuman's default skeleton, CMU's, or the model's own joint names are "
                                     "recognised; other skeletons need --joint-map")
                         ->check(CLI::ExistingFile);
  command.add_option("--frame", arguments.frame, "Frame of the BVH file, counted from 0")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str()
      ->needs(bvh);
  command
      .add_option("--joint-map", arguments.joint_map,
                  "JSON skeleton map: {\"joints\": {\"<model joint>\": \"<BVH joint>\", ...}, \"up\": \"+Y\", "
                  "\"forward\": \"+Z\", \"metres_per_unit\": 0.01}")
      ->check(CLI::ExistingFile)
      ->needs(bvh);
  return bvh;
}

std::string retargetSummary(const BvhRetargeter& retargeter, const RetargetedFrame& frame) {
  char figures[160];
  std::snprintf(figures, sizeof(figures), "mean %.1f mm, largest %.1f mm over %zu joints",
                1000.0 * frame.meanJointError(), 1000.0 * frame.maxJointError(), retargeter.comparedJoints().size());
  std::string line = "retargeted with the " + retargeter.map().name + " map: joints to the BVH's " + figures;
  if (!frame.clamped_joints.empty()) {
    line += "; clamped to the joint limits:";
    for (const auto& [joint, excess] : frame.clamped_joints) {
      char item[96];
      std::snprintf(item, sizeof(item), " %s (%.2f rad over)", joint.c_str(), excess);
      line += item;
    }
  }
  return line;
}

BodyParameters bodyFromBvh(const BodyModel& model, const BvhBodyArguments& arguments, std::ostream& out) {
  const BvhMotion motion = readBvh(arguments.bvh);
  if (motion.numFrames() == 0) throw Error(arguments.bvh + ": has no frames");
  if (arguments.frame >= motion.numFrames()) {
    throw Error(arguments.bvh + ": has " + std::to_string(motion.numFrames()) + " frames (0 to " +
                std::to_string(motion.numFrames() - 1) + "); --frame " + std::to_string(arguments.frame) +
                " is not one");
  }
  const BvhRetargeter retargeter(model, motion, skeletonMapFor(model, motion, arguments.bvh, arguments.joint_map));
  const RetargetedFrame frame = retargeter.retarget(arguments.frame);
  out << retargetSummary(retargeter, frame) << "\n";
  return frame.parameters;
}

}  // namespace humanfit::cli
