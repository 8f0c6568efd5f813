// The canonical poses of the start hypotheses (start_hypotheses.h). Sign conventions of
// the default rig (pose_prior_defaults.cpp): the body faces +Z, +Y is up, its left is +X;
// lifting a thigh or an arm forwards and dorsiflexing a foot are -X, bending the spine
// forwards or tilting the whole body forwards +X; raising the left arm sideways is +Z, the
// right -Z. Knees and elbows are set by flexion along their limit frames; the rest elbow is
// already bent by about 0.73 rad. A left value (x, y, z) is (x, -y, -z) on the right.
#include <Eigen/Geometry>
#include <algorithm>

#include "humanfit/bodymodel/pose_prior.h"
#include "humanfit/registration/start_hypotheses.h"

namespace humanfit {
namespace {

class CanonicalPoseBuilder {
 public:
  explicit CanonicalPoseBuilder(const BodyModel& model)
      : model_(model), limits_(defaultJointLimits(model)), pose_(Eigen::VectorXd::Zero(3 * model.numJoints())) {}

  bool has(const std::string& joint) const {
    return std::find(model_.joint_names.begin(), model_.joint_names.end(), joint) != model_.joint_names.end();
  }
  void set(const std::string& joint, double x, double y, double z) {
    pose_.segment<3>(3 * model_.jointIndex(joint)) = Eigen::Vector3d(x, y, z);
  }
  void setBoth(const std::string& base, double x, double y, double z) {
    set(base + "_l", x, y, z);
    set(base + "_r", x, -y, -z);
  }
  void flexBoth(const std::string& base, double flexion) {
    for (const char* side : {"_l", "_r"}) {
      const int k = model_.jointIndex(base + side);
      pose_.segment<3>(3 * k) = limits_.frames()[k] * Eigen::Vector3d(flexion, 0.0, 0.0);
    }
  }
  Eigen::VectorXd pose() const { return limits_.clamp(pose_); }

 private:
  const BodyModel& model_;
  JointLimits limits_;
  Eigen::VectorXd pose_;
};

bool hasDefaultRigJoints(const BodyModel& model) {
  const CanonicalPoseBuilder builder(model);
  const auto has = [&](const std::string& name) { return builder.has(name); };
  for (const char* base : {"thigh", "calf", "foot", "upperarm", "lowerarm"}) {
    if (!has(std::string(base) + "_l") || !has(std::string(base) + "_r")) return false;
  }
  return has("pelvis") && has("spine_01") && has("spine_02") && has("spine_03");
}

constexpr double kStraightElbow = -0.73;

Eigen::VectorXd armsUp(const BodyModel& model) {
  CanonicalPoseBuilder b(model);
  b.setBoth("upperarm", 0.0, 0.0, 2.0);
  b.flexBoth("lowerarm", kStraightElbow);
  return b.pose();
}

Eigen::VectorXd sitting(const BodyModel& model) {
  CanonicalPoseBuilder b(model);
  b.setBoth("thigh", -1.55, 0.0, 0.1);
  b.flexBoth("calf", 1.55);
  b.setBoth("upperarm", -0.7, 0.0, 0.0);
  b.flexBoth("lowerarm", 0.5);
  return b.pose();
}

Eigen::VectorXd kneeling(const BodyModel& model) {
  CanonicalPoseBuilder b(model);
  b.flexBoth("calf", 1.6);
  b.setBoth("foot", 0.7, 0.0, 0.0);
  return b.pose();
}

// Thighs against the chest, heels near the buttocks, trunk bent forwards, arms forwards.
Eigen::VectorXd squatting(const BodyModel& model) {
  CanonicalPoseBuilder b(model);
  const double tilt = 0.3;
  b.set("pelvis", tilt, 0.0, 0.0);
  b.setBoth("thigh", -1.9 - tilt, 0.0, 0.25);
  b.flexBoth("calf", 2.3);
  b.setBoth("foot", -0.4, 0.0, 0.0);
  for (const char* spine : {"spine_01", "spine_02", "spine_03"}) b.set(spine, 0.15, 0.0, 0.0);
  b.setBoth("upperarm", -1.0, 0.0, 0.0);
  b.flexBoth("lowerarm", 0.3);
  return b.pose();
}

// On the balls of the feet, heels raised, knees fully bent, trunk forwards, arms forwards.
Eigen::VectorXd crouching(const BodyModel& model) {
  CanonicalPoseBuilder b(model);
  const double tilt = 0.2;
  const double thigh_world = -2.1, knee = 2.4, foot_world = 0.7;  // foot_world 0: flat
  b.set("pelvis", tilt, 0.0, 0.0);
  b.setBoth("thigh", thigh_world - tilt, 0.0, 0.2);
  b.flexBoth("calf", knee);
  b.setBoth("foot", foot_world - (thigh_world + knee), 0.0, 0.0);
  if (b.has("ball_l") && b.has("ball_r")) b.setBoth("ball", -foot_world, 0.0, 0.0);  // the toes flat
  for (const char* spine : {"spine_01", "spine_02", "spine_03"}) b.set(spine, 0.2, 0.0, 0.0);
  b.setBoth("upperarm", -0.9, 0.0, 0.0);
  b.flexBoth("lowerarm", 0.5);
  return b.pose();
}

}  // namespace

std::vector<CanonicalPose> canonicalPoses(const BodyModel& model) {
  std::vector<CanonicalPose> poses = {{"standing", Eigen::VectorXd::Zero(3 * model.numJoints())}};
  if (!hasDefaultRigJoints(model)) return poses;
  poses.push_back({"arms_up", armsUp(model)});
  poses.push_back({"sitting", sitting(model)});
  poses.push_back({"kneeling", kneeling(model)});
  poses.push_back({"squatting", squatting(model)});
  poses.push_back({"crouching", crouching(model)});
  return poses;
}

}  // namespace humanfit
