// Shape prior, pose prior and joint-limit residual blocks (formulas in the header).
#include "humanfit/fitting/internal/prior_costs.h"

#include <ceres/autodiff_cost_function.h>

#include <cmath>
#include <string>

#include "humanfit/core/error.h"

namespace humanfit {
namespace {

class ShapePriorCost : public ceres::CostFunction {
 public:
  ShapePriorCost(int num_shape, double weight) : num_shape_(num_shape), root_weight_(std::sqrt(weight)) {
    set_num_residuals(num_shape);
    mutable_parameter_block_sizes()->push_back(num_shape);
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    for (int k = 0; k < num_shape_; ++k) residuals[k] = root_weight_ * parameters[0][k];
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::MatrixXd>(jacobians[0], num_shape_, num_shape_) =
          root_weight_ * Eigen::MatrixXd::Identity(num_shape_, num_shape_);
    }
    return true;
  }

 private:
  int num_shape_;
  double root_weight_;
};

class PosePriorCost : public ceres::CostFunction {
 public:
  PosePriorCost(const GaussianPosePrior& prior, const Eigen::VectorXd& joint_weights)
      : prior_(prior), root_weights_(prior.numPoseValues()) {
    for (int k = 0; k < prior.numPoseValues() / 3; ++k)
      root_weights_.segment<3>(3 * k).setConstant(std::sqrt(joint_weights[k]));
    set_num_residuals(prior.numPoseValues());
    mutable_parameter_block_sizes()->assign(prior.numPoseValues() / 3, 3);
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const int n = prior_.numPoseValues();
    Eigen::VectorXd pose(n);
    for (int k = 0; k < n / 3; ++k) pose.segment<3>(3 * k) = Eigen::Map<const Eigen::Vector3d>(parameters[k]);
    prior_.residuals(pose.data(), residuals);
    Eigen::Map<Eigen::VectorXd>(residuals, n).array() *= root_weights_.array();
    if (jacobians == nullptr) return true;
    const Eigen::MatrixXd& root_information = prior_.squareRootInformation();
    for (int k = 0; k < n / 3; ++k) {
      if (jacobians[k] == nullptr) continue;
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(jacobians[k], n, 3) =
          root_weights_.asDiagonal() * root_information.middleCols<3>(3 * k);
    }
    return true;
  }

 private:
  const GaussianPosePrior& prior_;
  Eigen::VectorXd root_weights_;  // 3#J: sqrt of the weight of each residual row's joint
};

// JointLimits::residuals is defined over the whole pose; this evaluates it with only
// joint `joint` set and keeps that joint's three residuals (which depend on it alone).
struct JointLimitResidual {
  const JointLimits& limits;
  int joint;
  double root_weight;
  template <typename T>
  bool operator()(const T* rotation, T* residuals) const {
    const int n = limits.numPoseValues();
    std::vector<T> pose(n, T(0)), all(n);
    for (int c = 0; c < 3; ++c) pose[3 * joint + c] = rotation[c];
    limits.residuals(pose.data(), all.data());
    for (int c = 0; c < 3; ++c) residuals[c] = root_weight * all[3 * joint + c];
    return true;
  }
};

}  // namespace

ceres::CostFunction* makeShapePriorCost(int num_shape, double weight) { return new ShapePriorCost(num_shape, weight); }

ceres::CostFunction* makePosePriorCost(const GaussianPosePrior& prior, double weight) {
  return new PosePriorCost(prior, Eigen::VectorXd::Constant(prior.numPoseValues() / 3, weight));
}

ceres::CostFunction* makePosePriorCost(const GaussianPosePrior& prior, const Eigen::VectorXd& joint_weights) {
  if (joint_weights.size() != prior.numPoseValues() / 3 || !(joint_weights.array() >= 0.0).all() ||
      !joint_weights.allFinite()) {
    throw Error("pose prior cost: expected " + std::to_string(prior.numPoseValues() / 3) +
                " finite joint weights >= 0, got " + std::to_string(joint_weights.size()));
  }
  return new PosePriorCost(prior, joint_weights);
}

ceres::CostFunction* makeJointLimitCost(const JointLimits& limits, int joint, double weight) {
  return new ceres::AutoDiffCostFunction<JointLimitResidual, 3, 3>(
      new JointLimitResidual{limits, joint, std::sqrt(weight)});
}

}  // namespace humanfit
