// Forward kinematics of BVH skeletons: local rotations and translations from the channels,
// world poses by accumulating them from the root (bvh.h states the conventions).

#include <cmath>
#include <string>

#include <Eigen/Geometry>

#include "humanfit/bodymodel/bvh.h"
#include "humanfit/core/error.h"

namespace humanfit {
namespace {

constexpr double kRadiansPerDegree = 3.14159265358979323846 / 180.0;

// Throws unless `joint` is a joint of `motion` whose channels lie inside `frames`.
void checkJoint(const BvhMotion& motion, int joint) {
  if (joint < 0 || joint >= motion.numJoints()) {
    throw Error("BVH joint " + std::to_string(joint) + " is out of range (the motion has " +
                std::to_string(motion.numJoints()) + " joints)");
  }
  const BvhJoint& data = motion.joints[joint];
  if (data.first_channel < 0 ||
      data.first_channel + static_cast<Eigen::Index>(data.channels.size()) > motion.frames.cols()) {
    throw Error("BVH joint '" + data.name + "': its channels (from column " + std::to_string(data.first_channel) +
                ") lie outside the " + std::to_string(motion.frames.cols()) + " columns of the frames");
  }
}

void checkFrame(const BvhMotion& motion, int frame) {
  if (frame < 0 || frame >= motion.numFrames()) {
    throw Error("BVH frame " + std::to_string(frame) + " is out of range (the motion has " +
                std::to_string(motion.numFrames()) + " frames, counted from 0)");
  }
}

void checkHierarchy(const BvhMotion& motion) {
  for (int joint = 0; joint < motion.numJoints(); ++joint) {
    const int parent = motion.joints[joint].parent;
    if ((joint == 0) != (parent == -1) || parent >= joint) {
      throw Error("BVH joint '" + motion.joints[joint].name + "' (" + std::to_string(joint) +
                  "): joint 0 must be the only root and every other joint's parent must come before it (parent " +
                  std::to_string(parent) + ")");
    }
  }
}

// World rotations and positions from local transforms given per joint.
template <typename LocalTransform>
BvhSkeletonPose accumulate(const BvhMotion& motion, const LocalTransform& local) {
  checkHierarchy(motion);
  const int joints = motion.numJoints();
  BvhSkeletonPose pose;
  pose.world_rotations.resize(static_cast<std::size_t>(joints));
  pose.positions.resize(joints, 3);
  pose.end_sites.resize(joints, 3);
  for (int joint = 0; joint < joints; ++joint) {
    Eigen::Matrix3d rotation;
    Eigen::Vector3d translation;
    local(joint, rotation, translation);
    const int parent = motion.joints[joint].parent;
    if (parent < 0) {
      pose.world_rotations[joint] = rotation;
      pose.positions.row(joint) = translation.transpose();
    } else {
      const Eigen::Matrix3d& parent_rotation = pose.world_rotations[parent];
      pose.world_rotations[joint] = parent_rotation * rotation;
      pose.positions.row(joint) = pose.positions.row(parent) + (parent_rotation * translation).transpose();
    }
    const BvhJoint& data = motion.joints[joint];
    pose.end_sites.row(joint) = pose.positions.row(joint);
    if (data.has_end_site) pose.end_sites.row(joint) += (pose.world_rotations[joint] * data.end_site).transpose();
  }
  return pose;
}

}  // namespace

Eigen::Matrix3d bvhLocalRotation(const BvhMotion& motion, int frame, int joint) {
  checkFrame(motion, frame);
  checkJoint(motion, joint);
  const BvhJoint& data = motion.joints[joint];
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  for (std::size_t k = 0; k < data.channels.size(); ++k) {
    const BvhChannel channel = data.channels[k];
    if (isBvhPositionChannel(channel)) continue;
    const double angle = motion.frames(frame, data.first_channel + static_cast<Eigen::Index>(k)) * kRadiansPerDegree;
    rotation = rotation * Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(bvhChannelAxis(channel))).toRotationMatrix();
  }
  return rotation;
}

Eigen::Vector3d bvhLocalTranslation(const BvhMotion& motion, int frame, int joint) {
  checkFrame(motion, frame);
  checkJoint(motion, joint);
  const BvhJoint& data = motion.joints[joint];
  Eigen::Vector3d translation = data.offset;
  for (std::size_t k = 0; k < data.channels.size(); ++k) {
    const BvhChannel channel = data.channels[k];
    if (!isBvhPositionChannel(channel)) continue;
    translation[bvhChannelAxis(channel)] += motion.frames(frame, data.first_channel + static_cast<Eigen::Index>(k));
  }
  return translation;
}

BvhSkeletonPose bvhForwardKinematics(const BvhMotion& motion, int frame) {
  checkFrame(motion, frame);
  return accumulate(motion, [&](int joint, Eigen::Matrix3d& rotation, Eigen::Vector3d& translation) {
    rotation = bvhLocalRotation(motion, frame, joint);
    translation = bvhLocalTranslation(motion, frame, joint);
  });
}

BvhSkeletonPose bvhRestPose(const BvhMotion& motion) {
  return accumulate(motion, [&](int joint, Eigen::Matrix3d& rotation, Eigen::Vector3d& translation) {
    rotation.setIdentity();
    translation = motion.joints[joint].offset;
  });
}

}  // namespace humanfit
