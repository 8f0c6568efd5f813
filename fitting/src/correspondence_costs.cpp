// Point-to-point and point-to-plane residuals read from the evaluated body.
#include "humanfit/fitting/internal/correspondence_costs.h"

#include <algorithm>

namespace humanfit {

CorrespondenceCost::CorrespondenceCost(const BodyEvaluationCallback& body, const ModelPoint& model_point,
                                       const Eigen::Vector3d& target, const Eigen::Vector3d* normal,
                                       double distance_scale)
    : body_(body),
      model_point_(model_point),
      target_(target),
      point_to_plane_(normal != nullptr),
      normal_(normal ? *normal : Eigen::Vector3d::Zero()),
      inverse_scale_(1.0 / distance_scale) {
  for (int c = 0; c < model_point_.num_corners; ++c) {
    const int vertex = model_point_.vertices[c];
    const int* joints = body.influencingJoints(vertex);
    joints_.insert(joints_.end(), joints, joints + body.numInfluencingJoints(vertex));
  }
  std::sort(joints_.begin(), joints_.end());
  joints_.erase(std::unique(joints_.begin(), joints_.end()), joints_.end());
  terms_.resize(joints_.size());
  for (int c = 0; c < model_point_.num_corners; ++c) {
    const int vertex = model_point_.vertices[c];
    const int* joints = body.influencingJoints(vertex);
    for (int s = 0; s < body.numInfluencingJoints(vertex); ++s) {
      const int block = static_cast<int>(std::lower_bound(joints_.begin(), joints_.end(), joints[s]) - joints_.begin());
      terms_[block].push_back({c, s});
    }
  }
  set_num_residuals(point_to_plane_ ? 1 : 3);
  std::vector<int32_t>* sizes = mutable_parameter_block_sizes();
  sizes->assign(joints_.size(), 3);
  if (body.numShape() > 0) sizes->push_back(body.numShape());
  sizes->push_back(3);
  sizes->push_back(1);
}

std::vector<double*> CorrespondenceCost::parameterBlocks(BodyParameterBlocks& blocks) const {
  std::vector<double*> pointers;
  for (int joint : joints_) pointers.push_back(blocks.jointBlock(joint));
  if (body_.numShape() > 0) pointers.push_back(blocks.shape.data());
  pointers.push_back(blocks.translation.data());
  pointers.push_back(&blocks.scale);
  return pointers;
}

Eigen::Vector3d CorrespondenceCost::modelPoint() const {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  for (int c = 0; c < model_point_.num_corners; ++c) {
    point += model_point_.weights[c] * body_.vertices().row(model_point_.vertices[c]).transpose();
  }
  return point;
}

bool CorrespondenceCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  // The values come from the callback, which evaluated the body at `parameters`.
  const Eigen::Vector3d difference = modelPoint() - target_;
  if (point_to_plane_) {
    residuals[0] = inverse_scale_ * normal_.dot(difference);
  } else {
    Eigen::Map<Eigen::Vector3d> point_residuals(residuals);
    point_residuals = inverse_scale_ * difference;
  }
  if (jacobians == nullptr) return true;

  // J_m (3 by n) of one block, then the residual rows: n^T J_m or J_m, scaled.
  using RowMajor3 = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>;
  auto store = [&](const RowMajor3& point_jacobian, double* out) {
    const Eigen::Index n = point_jacobian.cols();
    if (point_to_plane_) {
      Eigen::Map<Eigen::RowVectorXd>(out, n) = inverse_scale_ * normal_.transpose() * point_jacobian;
    } else {
      Eigen::Map<RowMajor3>(out, 3, n) = inverse_scale_ * point_jacobian;
    }
  };
  RowMajor3 point_jacobian;
  const int num_joint_blocks = static_cast<int>(joints_.size());
  for (int b = 0; b < num_joint_blocks; ++b) {
    if (jacobians[b] == nullptr) continue;
    point_jacobian.setZero(3, 3);
    for (const JointTerm& term : terms_[b]) {
      const int vertex = model_point_.vertices[term.corner];
      point_jacobian +=
          model_point_.weights[term.corner] *
          Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(body_.poseJacobian(vertex, term.slot));
    }
    store(point_jacobian, jacobians[b]);
  }
  int block = num_joint_blocks;
  const int num_shape = body_.numShape();
  if (num_shape > 0) {
    if (jacobians[block] != nullptr) {
      point_jacobian.setZero(3, num_shape);
      for (int c = 0; c < model_point_.num_corners; ++c) {
        point_jacobian += model_point_.weights[c] *
                          Eigen::Map<const RowMajor3>(body_.shapeJacobian(model_point_.vertices[c]), 3, num_shape);
      }
      store(point_jacobian, jacobians[block]);
    }
    ++block;
  }
  if (jacobians[block] != nullptr) store(RowMajor3::Identity(3, 3), jacobians[block]);
  ++block;
  if (jacobians[block] != nullptr) {
    point_jacobian.setZero(3, 1);
    for (int c = 0; c < model_point_.num_corners; ++c) {
      point_jacobian +=
          model_point_.weights[c] * Eigen::Map<const RowMajor3>(body_.scaleJacobian(model_point_.vertices[c]), 3, 1);
    }
    store(point_jacobian, jacobians[block]);
  }
  return true;
}

}  // namespace humanfit
