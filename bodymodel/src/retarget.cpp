// BVH retargeting onto a body model (retarget.h gives the method).
#include "humanfit/bodymodel/retarget.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <set>

#include "humanfit/bodymodel/pose_prior.h"
#include "humanfit/core/error.h"
#include "joint_position_fit.h"

namespace humanfit {
namespace {

// Bones shorter than this (metres) give no direction: CMU's skeleton has joints on top of
// each other (LeftThumb on LeftWrist, lowerneck on Chest2).
constexpr double kShortestBone = 1e-3;

// The smallest rotation taking direction `from` to direction `to` (both non-zero).
Eigen::Matrix3d smallestRotation(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  return Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix();
}

Eigen::Vector3d logRotation(const Eigen::Matrix3d& rotation) {
  const Eigen::AngleAxisd angle_axis(rotation);
  return angle_axis.angle() * angle_axis.axis();
}

int bvhJointIndex(const BvhMotion& motion, const std::string& name, const std::string& map_name) {
  for (int j = 0; j < motion.numJoints(); ++j) {
    if (motion.joints[j].name == name) return j;
  }
  throw Error("skeleton map " + map_name + ": the BVH has no joint '" + name + "'");
}

// Source positions and rotations in humanfit's frame.
struct SourcePose {
  Points positions;
  std::vector<Eigen::Matrix3d> rotations;
};

SourcePose toHumanfit(const BvhSkeletonPose& pose, const SkeletonMap& map) {
  SourcePose out;
  const int count = static_cast<int>(pose.world_rotations.size());
  out.positions.resize(count, 3);
  out.rotations.resize(count);
  for (int j = 0; j < count; ++j) {
    out.positions.row(j) = (map.metres_per_unit * map.to_humanfit * pose.positions.row(j).transpose()).transpose();
    out.rotations[j] = map.to_humanfit * pose.world_rotations[j] * map.to_humanfit.transpose();
  }
  return out;
}

}  // namespace

double RetargetedFrame::meanJointError() const { return joint_errors.size() ? joint_errors.mean() : 0.0; }
double RetargetedFrame::maxJointError() const { return joint_errors.size() ? joint_errors.maxCoeff() : 0.0; }

BvhRetargeter::BvhRetargeter(const BodyModel& model, const BvhMotion& motion, SkeletonMap map,
                             const RetargetOptions& options)
    : model_(model), motion_(motion), map_(std::move(map)), options_(options) {
  validateRetargetOptions(options);
  if (motion.numJoints() == 0) throw Error("retargeting: the BVH has no joints");
  if (!(map_.metres_per_unit > 0) || !std::isfinite(map_.metres_per_unit)) {
    throw Error("skeleton map " + map_.name + ": metres_per_unit must be positive");
  }
  // Resolve the names; joints_ in model order (parents first).
  mapped_index_.assign(model.numJoints(), -1);
  std::vector<std::pair<int, const SkeletonMapJoint*>> entries;
  std::set<int> sources;
  for (const SkeletonMapJoint& entry : map_.joints) {
    const auto found = std::find(model.joint_names.begin(), model.joint_names.end(), entry.model_joint);
    if (found == model.joint_names.end()) {
      throw Error("skeleton map " + map_.name + ": the model has no joint '" + entry.model_joint + "'");
    }
    const int model_joint = static_cast<int>(found - model.joint_names.begin());
    if (mapped_index_[model_joint] >= 0) {
      throw Error("skeleton map " + map_.name + ": model joint '" + entry.model_joint + "' is mapped twice");
    }
    if (!sources.insert(bvhJointIndex(motion, entry.bvh_joint, map_.name)).second) {
      throw Error("skeleton map " + map_.name + ": BVH joint '" + entry.bvh_joint + "' is mapped twice");
    }
    mapped_index_[model_joint] = 0;
    entries.emplace_back(model_joint, &entry);
  }
  std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  if (entries.empty() || entries.front().first != 0) {
    throw Error("skeleton map " + map_.name + ": the model's root joint '" + model.joint_names[0] + "' must be mapped");
  }
  for (const auto& [model_joint, entry] : entries) {
    mapped_index_[model_joint] = static_cast<int>(joints_.size());
    const int source_joint = bvhJointIndex(motion, entry->bvh_joint, map_.name);
    const int driver = entry->driver.empty() ? -1 : bvhJointIndex(motion, entry->driver, map_.name);
    joints_.push_back(
        {model_joint, source_joint, driver, entry->same_place, entry->align_to_bone, {}, Eigen::Matrix3d::Identity()});
  }
  if (comparedModelJoints().empty()) {
    throw Error("skeleton map " + map_.name + ": no joint is at the same place in both skeletons, nothing to fit to");
  }
  // Each mapped joint's nearest mapped ancestor, and the default drivers.
  for (std::size_t i = 1; i < joints_.size(); ++i) {
    int ancestor = model.parents[joints_[i].model_joint];
    while (mapped_index_[ancestor] < 0) ancestor = model.parents[ancestor];
    joints_[mapped_index_[ancestor]].mapped_children.push_back(static_cast<int>(i));
  }
  for (MappedJoint& joint : joints_) {
    if (joint.driver >= 0) continue;
    const bool one_child = joint.mapped_children.size() == 1;
    const int child_source = one_child ? joints_[joint.mapped_children[0]].source_joint : -1;
    joint.driver =
        one_child && motion.joints[child_source].parent >= 0 ? motion.joints[child_source].parent : joint.source_joint;
  }

  const SourcePose rest = toHumanfit(bvhRestPose(motion), map_);
  const int num_shape = options.fit_shape ? std::min(options.shape_components, model.numShapeComponents()) : 0;
  shape_ = Eigen::VectorXd::Zero(num_shape);
  fit_ = std::make_shared<detail::JointPositionFit>(model, num_shape);
  if (num_shape > 0) fitShapeToBoneLengths(rest.positions);
  computeRestAlignments(rest.positions);
}

// Gauss-Newton on sum_bones (|J_c(b) - J_a(b)| - L_ca)^2 + w^2 |b|^2 over the bones between
// each same-place joint c and its nearest same-place ancestor a; lengths do not depend on
// the rest posture, which differs between skeletons (CMU's arms hang down).
void BvhRetargeter::fitShapeToBoneLengths(const Points& rest_source) {
  std::vector<std::pair<int, int>> bones;  // (child, ancestor) indices into joints_
  std::vector<double> lengths;
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    if (!joints_[i].same_place) continue;
    int ancestor = model_.parents[joints_[i].model_joint];
    while (ancestor >= 0 && !(mapped_index_[ancestor] >= 0 && joints_[mapped_index_[ancestor]].same_place)) {
      ancestor = model_.parents[ancestor];
    }
    if (ancestor < 0) continue;
    const MappedJoint& above = joints_[mapped_index_[ancestor]];
    const double length = (rest_source.row(joints_[i].source_joint) - rest_source.row(above.source_joint)).norm();
    if (length < kShortestBone) continue;
    bones.emplace_back(joints_[i].model_joint, above.model_joint);
    lengths.push_back(length);
  }
  const int num_shape = static_cast<int>(shape_.size());
  const double weight_squared = options_.shape_weight * options_.shape_weight;
  for (int iteration = 0; iteration < 20 && !bones.empty(); ++iteration) {
    const Points joints = fit_->restJoints(shape_);
    Eigen::MatrixXd jacobian(bones.size(), num_shape);
    Eigen::VectorXd residual(bones.size());
    for (std::size_t e = 0; e < bones.size(); ++e) {
      const Eigen::Vector3d bone = (joints.row(bones[e].first) - joints.row(bones[e].second)).transpose();
      residual[e] = bone.norm() - lengths[e];
      const Eigen::Vector3d unit = bone.normalized();
      for (int b = 0; b < num_shape; ++b) {
        const Points& derivative = fit_->shapeDerivative(b);
        jacobian(e, b) = unit.dot((derivative.row(bones[e].first) - derivative.row(bones[e].second)).transpose());
      }
    }
    const Eigen::MatrixXd normal =
        jacobian.transpose() * jacobian + weight_squared * Eigen::MatrixXd::Identity(num_shape, num_shape);
    const Eigen::VectorXd step = -normal.ldlt().solve(jacobian.transpose() * residual + weight_squared * shape_);
    shape_ += step;
    if (step.norm() < 1e-9) break;
  }
}

void BvhRetargeter::computeRestAlignments(const Points& rest_source) {
  rest_joints_ = fit_->restJoints(shape_);
  for (MappedJoint& joint : joints_) {
    joint.rest_alignment = Eigen::Matrix3d::Identity();
    if (!alignsToBone(joint)) continue;
    const MappedJoint& child = joints_[joint.mapped_children[0]];
    const Eigen::Vector3d model_bone =
        (rest_joints_.row(child.model_joint) - rest_joints_.row(joint.model_joint)).transpose();
    const Eigen::Vector3d source_bone =
        (rest_source.row(child.source_joint) - rest_source.row(joint.source_joint)).transpose();
    if (model_bone.norm() >= kShortestBone && source_bone.norm() >= kShortestBone) {
      joint.rest_alignment = smallestRotation(model_bone, source_bone);
    }
  }
}

bool BvhRetargeter::alignsToBone(const MappedJoint& joint) const {
  return joint.align_to_bone && joint.mapped_children.size() == 1;
}

std::vector<int> BvhRetargeter::comparedModelJoints() const {
  std::vector<int> compared;
  for (const MappedJoint& joint : joints_) {
    if (joint.same_place) compared.push_back(joint.model_joint);
  }
  return compared;
}

std::vector<std::string> BvhRetargeter::comparedJoints() const {
  std::vector<std::string> names;
  for (int k : comparedModelJoints()) names.push_back(model_.joint_names[k]);
  return names;
}

Points BvhRetargeter::sourceTargets(const Points& source_positions) const {
  Points targets(comparedModelJoints().size(), 3);
  int row = 0;
  for (const MappedJoint& joint : joints_) {
    if (joint.same_place) targets.row(row++) = source_positions.row(joint.source_joint);
  }
  return targets;
}

Eigen::Vector3d BvhRetargeter::meanOffset(const Points& source_positions, const Eigen::VectorXd& pose) const {
  const Points posed = fit_->posedJoints(pose, shape_, Eigen::Vector3d::Zero());
  const std::vector<int> compared = comparedModelJoints();
  const Points targets = sourceTargets(source_positions);
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < compared.size(); ++i) offset += (targets.row(i) - posed.row(compared[i])).transpose();
  return offset / static_cast<double>(compared.size());
}

Points BvhRetargeter::sourceJointPositions(int frame) const {
  return toHumanfit(bvhForwardKinematics(motion_, frame), map_).positions;
}

Eigen::VectorXd BvhRetargeter::analyticPose(const Points& positions,
                                            const std::vector<Eigen::Matrix3d>& rotations) const {
  const int num_joints = model_.numJoints();
  std::vector<Eigen::Matrix3d> world(num_joints, Eigen::Matrix3d::Identity());
  for (int k = 0; k < num_joints; ++k) {
    const int parent = model_.parents[k];
    const int index = mapped_index_[k];
    if (index < 0) {  // unmapped: no rotation of its own
      world[k] = parent >= 0 ? world[parent] : Eigen::Matrix3d::Identity();
      continue;
    }
    const MappedJoint& joint = joints_[index];
    Eigen::Matrix3d rotation = rotations[joint.driver] * joint.rest_alignment;
    if (alignsToBone(joint)) {
      const MappedJoint& child = joints_[joint.mapped_children[0]];
      const Eigen::Vector3d model_bone = (rest_joints_.row(child.model_joint) - rest_joints_.row(k)).transpose();
      const Eigen::Vector3d source_bone =
          (positions.row(child.source_joint) - positions.row(joint.source_joint)).transpose();
      if (model_bone.norm() >= kShortestBone && source_bone.norm() >= kShortestBone) {
        rotation = smallestRotation(rotation * model_bone, source_bone) * rotation;
      }
    } else if (parent >= 0) {
      // Not aligned to a bone (a leaf, a hand): its BVH rotation relative to the mapped
      // ancestor's driver, in the model's rest frame.
      int ancestor = parent;
      while (mapped_index_[ancestor] < 0) ancestor = model_.parents[ancestor];
      const MappedJoint& above = joints_[mapped_index_[ancestor]];
      const Eigen::Matrix3d relative = rotations[above.driver].transpose() * rotations[joint.driver];
      rotation = world[parent] * above.rest_alignment.transpose() * relative * above.rest_alignment;
    }
    world[k] = rotation;
  }
  Eigen::VectorXd pose(3 * num_joints);
  for (int k = 0; k < num_joints; ++k) {
    const int parent = model_.parents[k];
    const Eigen::Matrix3d local = parent >= 0 ? Eigen::Matrix3d(world[parent].transpose() * world[k]) : world[k];
    pose.segment<3>(3 * k) = logRotation(local);
  }
  return pose;
}

RetargetedFrame BvhRetargeter::retarget(int frame) const {
  const SourcePose source = toHumanfit(bvhForwardKinematics(motion_, frame), map_);
  RetargetedFrame result;
  BodyParameters& parameters = result.parameters;
  parameters = BodyParameters::restPose(model_);
  parameters.shape = shape_;
  parameters.pose = analyticPose(source.positions, source.rotations);
  parameters.translation = meanOffset(source.positions, parameters.pose);
  const JointLimits limits = defaultJointLimits(model_);
  if (options_.clamp_to_joint_limits) {
    for (int k = 1; k < model_.numJoints(); ++k) {
      const double excess = limits.excess(parameters.pose.segment<3>(3 * k), k);
      if (excess > options_.reported_excess) result.clamped_joints.emplace_back(model_.joint_names[k], excess);
    }
  }
  const Points targets = sourceTargets(source.positions);
  if (options_.fit_joint_positions) {
    Eigen::VectorXd unused_shape = shape_;
    detail::JointPositionFitOptions fit_options;
    fit_options.held_joint_weight = options_.driven_joint_weight;
    for (int k = 1; k < model_.numJoints(); ++k) {
      if (mapped_index_[k] < 0 || !joints_[mapped_index_[k]].same_place) fit_options.held_joints.push_back(k);
    }
    fit_->fit(comparedModelJoints(), targets, options_.clamp_to_joint_limits ? &limits : nullptr, false, fit_options,
              parameters.pose, parameters.translation, unused_shape);
  }
  if (options_.clamp_to_joint_limits) {
    parameters.pose = limits.clamp(parameters.pose);
    parameters.translation = meanOffset(source.positions, parameters.pose);
  }
  const Points posed = fit_->posedJoints(parameters.pose, shape_, parameters.translation);
  const std::vector<int> compared = comparedModelJoints();
  result.joint_errors.resize(compared.size());
  for (std::size_t i = 0; i < compared.size(); ++i)
    result.joint_errors[i] = (posed.row(compared[i]) - targets.row(i)).norm();
  return result;
}

}  // namespace humanfit
