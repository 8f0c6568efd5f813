// Hand-set pose prior and joint limits for the game_engine rig of the default model.
//
// Conventions (docs/ARCHITECTURE.md): the body faces +Z, +Y is up, the body's left is +X;
// pose values are axis-angle vectors relative to the parent in world-aligned rest frames, and pose zero
// is MakeHuman's rest A-pose (arms about 45 degrees below horizontal, elbows slightly bent).
// Hence: bending the spine or the head forwards is +X, lifting a thigh forwards is -X,
// bending a knee is +X, raising the left arm sideways is +Z (the right arm -Z).
//
// Limits are boxes on the axis-angle vector measured along a joint frame: the world axes,
// except for the hinges (knees, elbows), whose frame is (flexion axis, bone axis, their
// cross product) taken from the rest skeleton, so that "no hyperextension" is one bound.
// The values are deliberately generous ranges of motion (roughly the clinical ranges,
// e.g. knee flexion 0..145 degrees, elbow 0..140 degrees): they exist to stop a fit from
// bending joints backwards, not to describe typical poses; the Gaussian prior does that.
#include <cmath>
#include <Eigen/Geometry>
#include <limits>
#include <string>

#include "humanfit/bodymodel/pose_prior.h"

namespace humanfit {
namespace {

enum class JointFrame { kWorld, kKneeHinge, kElbowHinge };

struct JointDefaults {
  JointFrame frame;
  Eigen::Vector3d standard_deviation;  // radians, along the world axes
  Eigen::Vector3d lower;               // radians, along the joint frame's axes
  Eigen::Vector3d upper;
};

bool startsWith(const std::string& name, const char* prefix) { return name.rfind(prefix, 0) == 0; }

JointDefaults defaultsFor(const std::string& name) {
  using V = Eigen::Vector3d;
  const double pi = M_PI;
  const bool left = name.size() > 2 && name.compare(name.size() - 2, 2, "_l") == 0;
  if (startsWith(name, "spine_"))
    return {JointFrame::kWorld, V(0.2, 0.15, 0.12), V(-0.5, -0.6, -0.5), V(0.8, 0.6, 0.5)};
  if (name == "neck_01") return {JointFrame::kWorld, V(0.3, 0.35, 0.2), V(-0.7, -1.0, -0.6), V(0.9, 1.0, 0.6)};
  if (name == "head") return {JointFrame::kWorld, V(0.3, 0.35, 0.2), V(-0.7, -0.9, -0.6), V(0.7, 0.9, 0.6)};
  if (startsWith(name, "clavicle_"))
    return {JointFrame::kWorld, V(0.12, 0.15, 0.15), V(-0.5, -0.5, -0.5), V(0.5, 0.5, 0.5)};
  if (startsWith(name, "upperarm_"))
    return {JointFrame::kWorld, V(0.5, 0.5, 0.5), V(-2.5, -2.5, -2.5), V(2.5, 2.5, 2.5)};
  // Elbow frame axes: flexion (rest elbow is bent by about 0.75 rad), pronation about the
  // forearm, and a small sideways play.
  if (startsWith(name, "lowerarm_"))
    return {JointFrame::kElbowHinge, V(0.5, 0.5, 0.3), V(-0.85, -1.4, -0.25), V(1.9, 1.4, 0.25)};
  if (startsWith(name, "hand_")) return {JointFrame::kWorld, V(0.4, 0.3, 0.4), V(-1.3, -1.3, -1.3), V(1.3, 1.3, 1.3)};
  if (startsWith(name, "thigh_")) {
    // Abduction (outwards: +Z for the left thigh, -Z for the right) is wider than adduction.
    const V lower(-2.2, -0.8, left ? -0.5 : -0.9);
    const V upper(0.6, 0.8, left ? 0.9 : 0.5);
    return {JointFrame::kWorld, V(0.4, 0.25, 0.25), lower, upper};
  }
  if (startsWith(name, "calf_"))
    return {JointFrame::kKneeHinge, V(0.5, 0.1, 0.1), V(-0.1, -0.4, -0.2), V(2.5, 0.4, 0.2)};
  if (startsWith(name, "foot_")) return {JointFrame::kWorld, V(0.3, 0.2, 0.2), V(-0.9, -0.5, -0.5), V(0.8, 0.5, 0.5)};
  if (startsWith(name, "ball_")) return {JointFrame::kWorld, V(0.3, 0.1, 0.1), V(-0.8, -0.2, -0.2), V(0.6, 0.2, 0.2)};
  if (startsWith(name, "thumb_")) return {JointFrame::kWorld, V(0.3, 0.3, 0.3), V(-1.2, -1.2, -1.2), V(1.2, 1.2, 1.2)};
  for (const char* finger : {"index_", "middle_", "ring_", "pinky_"}) {
    if (startsWith(name, finger)) return {JointFrame::kWorld, V(0.3, 0.3, 0.4), V(-1.8, -1.8, -1.8), V(1.8, 1.8, 1.8)};
  }
  return {JointFrame::kWorld, V(1.0, 1.0, 1.0), V(-pi, -pi, -pi), V(pi, pi, pi)};
}

// Columns: flexion axis, bone axis (joint to its first child), their cross product.
Eigen::Matrix3d hingeFrame(const Eigen::Vector3d& flexion_hint, const Eigen::Vector3d& bone) {
  const Eigen::Vector3d along = bone.normalized();
  const Eigen::Vector3d flexion = (flexion_hint - flexion_hint.dot(along) * along).normalized();
  Eigen::Matrix3d frame;
  frame.col(0) = flexion;
  frame.col(1) = along;
  frame.col(2) = flexion.cross(along);
  return frame;
}

int firstChild(const BodyModel& model, int joint) {
  for (int k = joint + 1; k < model.numJoints(); ++k) {
    if (model.parents[k] == joint) return k;
  }
  return -1;
}

Eigen::Matrix3d jointFrame(const BodyModel& model, const Points& rest_joints, int joint, JointFrame kind) {
  const int child = firstChild(model, joint);
  const int parent = model.parents[joint];
  if (kind == JointFrame::kWorld || child < 0 || parent < 0) return Eigen::Matrix3d::Identity();
  const Eigen::Vector3d here = rest_joints.row(joint).transpose();
  const Eigen::Vector3d bone = rest_joints.row(child).transpose() - here;
  if (kind == JointFrame::kKneeHinge) return hingeFrame(Eigen::Vector3d::UnitX(), bone);
  // Elbow: flexing rotates the upper arm's direction towards the forearm's, about their
  // cross product.
  const Eigen::Vector3d upper_arm = here - rest_joints.row(parent).transpose();
  return hingeFrame(upper_arm.cross(bone), bone);
}

}  // namespace

GaussianPosePrior defaultPosePrior(const BodyModel& model) {
  const int n = 3 * model.numJoints();
  Eigen::VectorXd variances = Eigen::VectorXd::Ones(n);
  for (int k = 1; k < model.numJoints(); ++k) {
    variances.segment<3>(3 * k) = defaultsFor(model.joint_names[k]).standard_deviation.array().square();
  }
  return GaussianPosePrior::fromVariances(Eigen::VectorXd::Zero(n), variances);
}

JointLimits defaultJointLimits(const BodyModel& model) {
  const int num_joints = model.numJoints();
  const Points rest_joints = model.joint_regressor * model.template_vertices;
  std::vector<Eigen::Matrix3d> frames(num_joints, Eigen::Matrix3d::Identity());
  const double infinity = std::numeric_limits<double>::infinity();
  Eigen::VectorXd lower = Eigen::VectorXd::Constant(3 * num_joints, -infinity);
  Eigen::VectorXd upper = Eigen::VectorXd::Constant(3 * num_joints, infinity);
  for (int k = 1; k < num_joints; ++k) {  // the root rotates freely
    const JointDefaults defaults = defaultsFor(model.joint_names[k]);
    frames[k] = jointFrame(model, rest_joints, k, defaults.frame);
    lower.segment<3>(3 * k) = defaults.lower;
    upper.segment<3>(3 * k) = defaults.upper;
  }
  return JointLimits(std::move(frames), std::move(lower), std::move(upper));
}

}  // namespace humanfit
