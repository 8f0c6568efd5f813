// Groups of point-to-point or point-to-plane residuals read from the evaluated body.
#include "humanfit/fitting/internal/correspondence_costs.h"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace humanfit {
namespace {

using RowMajor3 = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>;
using RowMajor33 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

}  // namespace

std::vector<int> jointsMoving(const BodyEvaluationCallback& body, const ModelPoint& model_point) {
  std::vector<int> joints;
  for (int c = 0; c < model_point.num_corners; ++c) {
    const int vertex = model_point.vertices[c];
    const int* first = body.influencingJoints(vertex);
    std::vector<int> merged;
    std::set_union(joints.begin(), joints.end(), first, first + body.numInfluencingJoints(vertex),
                   std::back_inserter(merged));
    joints.swap(merged);
  }
  return joints;
}

CorrespondenceGroupCost::CorrespondenceGroupCost(const BodyEvaluationCallback& body, std::vector<int> joints,
                                                 const RobustLoss& loss, bool point_to_plane, double distance_scale)
    : body_(body),
      joints_(std::move(joints)),
      loss_(loss),
      point_to_plane_(point_to_plane),
      inverse_scale_(1.0 / distance_scale) {
  std::vector<int32_t>* sizes = mutable_parameter_block_sizes();
  sizes->assign(joints_.size(), 3);
  if (body.numShape() > 0) sizes->push_back(body.numShape());
  sizes->push_back(3);
  sizes->push_back(1);
  set_num_residuals(0);
}

void CorrespondenceGroupCost::addPair(const ModelPoint& model_point, const Eigen::Vector3d& target,
                                      const Eigen::Vector3d& normal, double weight) {
  pairs_.push_back({model_point, target, normal, weight});
  set_num_residuals(numPairs() * (point_to_plane_ ? 1 : 3) + 1);
}

std::vector<double*> CorrespondenceGroupCost::parameterBlocks(BodyParameterBlocks& blocks) const {
  std::vector<double*> pointers;
  for (int joint : joints_) pointers.push_back(blocks.jointBlock(joint));
  if (body_.numShape() > 0) pointers.push_back(blocks.shape.data());
  pointers.push_back(blocks.translation.data());
  pointers.push_back(&blocks.scale);
  return pointers;
}

int CorrespondenceGroupCost::rawResidual(const Pair& pair, double* r, Eigen::Matrix3d& rows) const {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  for (int c = 0; c < pair.model_point.num_corners; ++c) {
    point += pair.model_point.weights[c] * body_.vertices().row(pair.model_point.vertices[c]).transpose();
  }
  const Eigen::Vector3d difference = point - pair.target;
  if (point_to_plane_) {
    r[0] = inverse_scale_ * pair.normal.dot(difference);
    rows.row(0) = inverse_scale_ * pair.normal.transpose();
    return 1;
  }
  for (int i = 0; i < 3; ++i) r[i] = inverse_scale_ * difference[i];
  rows = inverse_scale_ * Eigen::Matrix3d::Identity();
  return 3;
}

bool CorrespondenceGroupCost::Evaluate(double const* const* /*parameters*/, double* residuals,
                                       double** jacobians) const {
  // The values come from the callback, which evaluated the body at the parameters.
  if (point_to_plane_) {
    evaluatePairs<1>(residuals, jacobians);
  } else {
    evaluatePairs<3>(residuals, jacobians);
  }
  return true;
}

template <int Rows>
void CorrespondenceGroupCost::evaluatePairs(double* residuals, double** jacobians) const {
  using BlockRows = Eigen::Matrix<double, Rows, 3, Eigen::RowMajor>;
  using ShapeRows = Eigen::Matrix<double, Rows, Eigen::Dynamic, Eigen::RowMajor>;
  const int num_joint_blocks = static_cast<int>(joints_.size());
  const int num_shape = body_.numShape();
  const int translation_block = num_joint_blocks + (num_shape > 0 ? 1 : 0);
  RowMajor3 shape_jacobian(3, num_shape);
  double rest = 0.0;  // sum of a (rho(s) - rho'(s) s)
  for (int p = 0; p < numPairs(); ++p) {
    const Pair& pair = pairs_[p];
    const ModelPoint& model_point = pair.model_point;
    double r[3];
    Eigen::Matrix3d to_residual;
    rawResidual(pair, r, to_residual);
    double squared = 0.0;
    for (int i = 0; i < Rows; ++i) squared += r[i] * r[i];
    double rho[3];
    loss_.evaluateSquared(squared, rho);
    rest += pair.weight * std::max(0.0, rho[0] - rho[1] * squared);
    const double root_weight = std::sqrt(pair.weight * rho[1]);
    for (int i = 0; i < Rows; ++i) residuals[Rows * p + i] = root_weight * r[i];
    if (jacobians == nullptr) continue;
    // d residuals / d model point; each block's rows are m times d model point / d block.
    const BlockRows m = root_weight * to_residual.topRows<Rows>();
    const auto rowsOf = [&](int block) { return Eigen::Map<BlockRows>(jacobians[block] + 3 * Rows * p); };
    for (int b = 0; b < num_joint_blocks; ++b) {
      if (jacobians[b] != nullptr) rowsOf(b).setZero();
    }
    for (int c = 0; c < model_point.num_corners; ++c) {
      const int vertex = model_point.vertices[c];
      const int* joints = body_.influencingJoints(vertex);
      const int num_influencing = body_.numInfluencingJoints(vertex);
      const BlockRows weighted = model_point.weights[c] * m;
      int b = 0;
      for (int slot = 0; slot < num_influencing; ++slot) {
        while (joints_[b] != joints[slot]) ++b;  // both ascending; the group holds every joint
        if (jacobians[b] == nullptr) continue;
        rowsOf(b).noalias() += weighted * Eigen::Map<const RowMajor33>(body_.poseJacobian(vertex, slot));
      }
    }
    if (num_shape > 0 && jacobians[num_joint_blocks] != nullptr) {
      shape_jacobian.setZero();
      for (int c = 0; c < model_point.num_corners; ++c) {
        shape_jacobian += model_point.weights[c] *
                          Eigen::Map<const RowMajor3>(body_.shapeJacobian(model_point.vertices[c]), 3, num_shape);
      }
      Eigen::Map<ShapeRows>(jacobians[num_joint_blocks] + Rows * num_shape * p, Rows, num_shape).noalias() =
          m * shape_jacobian;
    }
    if (jacobians[translation_block] != nullptr) rowsOf(translation_block) = m;
    if (jacobians[translation_block + 1] != nullptr) {
      Eigen::Vector3d unscaled = Eigen::Vector3d::Zero();
      for (int c = 0; c < model_point.num_corners; ++c) {
        unscaled +=
            model_point.weights[c] * Eigen::Map<const Eigen::Vector3d>(body_.scaleJacobian(model_point.vertices[c]));
      }
      Eigen::Map<Eigen::Matrix<double, Rows, 1>>(jacobians[translation_block + 1] + Rows * p) = m * unscaled;
    }
  }
  const int last = Rows * numPairs();
  residuals[last] = std::sqrt(rest);
  if (jacobians == nullptr) return;
  const std::vector<int32_t>& sizes = parameter_block_sizes();
  for (std::size_t b = 0; b < sizes.size(); ++b) {
    if (jacobians[b] != nullptr) std::fill_n(jacobians[b] + last * sizes[b], sizes[b], 0.0);
  }
}

}  // namespace humanfit
