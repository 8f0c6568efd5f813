#include "humanfit/bodymodel/body_motion_bvh.h"

#include <Eigen/Geometry>
#include <cmath>

#include "humanfit/bodymodel/rotation.h"
#include "humanfit/core/error.h"

namespace humanfit {
namespace {

constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;
constexpr double kEndSiteLength = 0.05;  // metres

// Euler angles (degrees) with R = Rz(z) Ry(y) Rx(x), in channel order (z, y, x).
Eigen::Vector3d zyxDegrees(const Eigen::Matrix3d& rotation) {
  return rotation.eulerAngles(2, 1, 0) * kDegreesPerRadian;
}

}  // namespace

BvhMotion bodyMotionToBvh(const BodyModel& model, const std::vector<BodyParameters>& frames, double frame_time) {
  if (frames.empty()) throw Error("bodyMotionToBvh: no frames");
  if (!(frame_time > 0) || !std::isfinite(frame_time)) throw Error("bodyMotionToBvh: the frame time must be positive");
  const BodyParameters& first = frames.front();
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const BodyParameters& frame = frames[f];
    if (frame.scale != 1.0)
      throw Error("bodyMotionToBvh: frame " + std::to_string(f) + " has scale " + std::to_string(frame.scale) +
                  "; a BVH skeleton needs scale 1");
    if (frame.pose.size() != 3 * model.numJoints())
      throw Error("bodyMotionToBvh: frame " + std::to_string(f) + " has a pose of the wrong size");
    const Eigen::Index common = std::min(frame.shape.size(), first.shape.size());
    const bool same_shape = frame.shape.head(common) == first.shape.head(common) &&
                            frame.shape.tail(frame.shape.size() - common).isZero(0) &&
                            first.shape.tail(first.shape.size() - common).isZero(0);
    if (!same_shape)
      throw Error("bodyMotionToBvh: frame " + std::to_string(f) +
                  " has another shape than frame 0; a BVH skeleton cannot change its bone lengths");
  }
  ForwardOptions joints_only;
  joints_only.compute_vertices = false;
  const Points rest = evaluateBody(model, first, joints_only).rest_joints;

  BvhMotion motion;
  motion.frame_time = frame_time;
  const int num_joints = model.numJoints();
  std::vector<int> children(num_joints, 0);
  for (int k = 1; k < num_joints; ++k) ++children[model.parents[k]];
  int channel = 0;
  for (int k = 0; k < num_joints; ++k) {
    BvhJoint joint;
    joint.name = model.joint_names[k];
    joint.parent = model.parents[k];
    joint.offset = k == 0 ? Eigen::Vector3d(rest.row(0).transpose())
                          : Eigen::Vector3d((rest.row(k) - rest.row(joint.parent)).transpose());
    if (k == 0) joint.channels = {BvhChannel::Xposition, BvhChannel::Yposition, BvhChannel::Zposition};
    joint.channels.insert(joint.channels.end(), {BvhChannel::Zrotation, BvhChannel::Yrotation, BvhChannel::Xrotation});
    joint.first_channel = channel;
    channel += static_cast<int>(joint.channels.size());
    if (children[k] == 0) {
      joint.has_end_site = true;
      const Eigen::Vector3d along =
          k == 0 || joint.offset.norm() == 0 ? Eigen::Vector3d::UnitY() : joint.offset.normalized();
      joint.end_site = kEndSiteLength * along;
    }
    motion.joints.push_back(joint);
  }
  // BVH wants a depth-first order; model joints only promise parents before children.
  std::vector<int> order;
  std::vector<int> stack = {0};
  while (!stack.empty()) {
    const int k = stack.back();
    stack.pop_back();
    order.push_back(k);
    for (int child = num_joints - 1; child > k; --child) {
      if (model.parents[child] == k) stack.push_back(child);
    }
  }
  std::vector<int> position(num_joints);
  for (int i = 0; i < num_joints; ++i) position[order[i]] = i;
  std::vector<BvhJoint> ordered(num_joints);
  channel = 0;
  for (int i = 0; i < num_joints; ++i) {
    ordered[i] = motion.joints[order[i]];
    if (ordered[i].parent >= 0) ordered[i].parent = position[ordered[i].parent];
    ordered[i].first_channel = channel;
    channel += static_cast<int>(ordered[i].channels.size());
  }
  motion.joints = std::move(ordered);

  motion.frames.resize(static_cast<Eigen::Index>(frames.size()), channel);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const BodyState<double> state = evaluateBody(model, frames[f], joints_only);
    for (int i = 0; i < num_joints; ++i) {
      const int k = order[i];
      const BvhJoint& joint = motion.joints[i];
      int column = joint.first_channel;
      if (k == 0) {
        const Eigen::Vector3d root = state.posed_joints.row(0).transpose() - joint.offset;
        motion.frames.block<1, 3>(f, column) = root.transpose();
        column += 3;
      }
      const Eigen::Matrix3d local = axisAngleToRotation(frames[f].pose.data() + 3 * k);
      motion.frames.block<1, 3>(f, column) = zyxDegrees(local).transpose();
    }
  }
  return motion;
}

}  // namespace humanfit
