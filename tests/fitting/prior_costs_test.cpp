// The regulariser residual blocks (prior_costs.h) on hand-made priors and limits: residuals
// against the header's formulas, computed here, and Jacobians against central differences.
#include "humanfit/fitting/internal/prior_costs.h"

#include <ceres/cost_function.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <vector>

#include "test_support/error_message.h"

namespace humanfit {
namespace {

// Residuals of `cost` at the parameter blocks `blocks` (and their Jacobians when asked).
Eigen::VectorXd evaluate(const ceres::CostFunction& cost, std::vector<std::vector<double>> blocks,
                         std::vector<Eigen::MatrixXd>* jacobians = nullptr) {
  std::vector<const double*> parameters;
  for (const auto& block : blocks) parameters.push_back(block.data());
  Eigen::VectorXd residuals(cost.num_residuals());
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> storage;
  std::vector<double*> jacobian_pointers;
  if (jacobians) {
    for (int size : cost.parameter_block_sizes()) storage.emplace_back(cost.num_residuals(), size);
    for (auto& matrix : storage) jacobian_pointers.push_back(matrix.data());
  }
  EXPECT_TRUE(cost.Evaluate(parameters.data(), residuals.data(), jacobians ? jacobian_pointers.data() : nullptr));
  if (jacobians) {
    jacobians->clear();
    for (const auto& matrix : storage) jacobians->push_back(matrix);
  }
  return residuals;
}

// Each Jacobian against central differences of the residuals (h = 1e-6; the costs are
// linear or piecewise linear, so away from a kink the difference is exact to rounding).
void expectJacobiansMatchDifferences(const ceres::CostFunction& cost, const std::vector<std::vector<double>>& blocks) {
  std::vector<Eigen::MatrixXd> jacobians;
  evaluate(cost, blocks, &jacobians);
  const double h = 1e-6;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    for (std::size_t i = 0; i < blocks[b].size(); ++i) {
      std::vector<std::vector<double>> plus = blocks, minus = blocks;
      plus[b][i] += h;
      minus[b][i] -= h;
      const Eigen::VectorXd difference = (evaluate(cost, plus) - evaluate(cost, minus)) / (2 * h);
      EXPECT_LT((jacobians[b].col(static_cast<Eigen::Index>(i)) - difference).cwiseAbs().maxCoeff(), 1e-8)
          << "block " << b << ", value " << i;
    }
  }
}

TEST(PriorCosts, ShapePriorIsTheRootWeightTimesTheBetas) {
  const std::unique_ptr<ceres::CostFunction> cost(makeShapePriorCost(4, 9.0));
  ASSERT_EQ(cost->num_residuals(), 4);
  ASSERT_THAT(cost->parameter_block_sizes(), ::testing::ElementsAre(4));
  const Eigen::VectorXd residuals = evaluate(*cost, {{0.5, -1.0, 2.0, 0.0}});
  EXPECT_LT((residuals - Eigen::Vector4d(1.5, -3.0, 6.0, 0.0)).cwiseAbs().maxCoeff(), 1e-15);
  expectJacobiansMatchDifferences(*cost, {{0.5, -1.0, 2.0, 0.0}});
}

// A three-joint prior: mean mu, per-value standard deviations sigma (the root's ignored).
const Eigen::VectorXd kMean = (Eigen::VectorXd(9) << 9, 9, 9, 0.1, -0.2, 0.0, 0.3, 0.0, -0.1).finished();
const Eigen::VectorXd kSigma = (Eigen::VectorXd(9) << 1, 1, 1, 0.2, 0.5, 0.1, 0.4, 0.25, 0.3).finished();
const std::vector<std::vector<double>> kPose = {{0.7, -0.3, 2.0}, {0.5, 0.4, -0.1}, {0.1, 0.2, 0.3}};

TEST(PriorCosts, PosePriorIsTheWeightedMahalanobisResidualWithoutTheRoot) {
  const GaussianPosePrior prior = GaussianPosePrior::fromVariances(kMean, kSigma.cwiseAbs2());
  const std::unique_ptr<ceres::CostFunction> uniform(makePosePriorCost(prior, 4.0));
  ASSERT_EQ(uniform->num_residuals(), 9);
  ASSERT_THAT(uniform->parameter_block_sizes(), ::testing::ElementsAre(3, 3, 3));
  const Eigen::VectorXd residuals = evaluate(*uniform, kPose);
  Eigen::VectorXd weights(3);
  weights << 5.0, 0.25, 16.0;  // per joint; the root's has no effect
  const std::unique_ptr<ceres::CostFunction> per_joint(makePosePriorCost(prior, weights));
  const Eigen::VectorXd weighted = evaluate(*per_joint, kPose);
  for (int k = 0; k < 3; ++k) {
    for (int c = 0; c < 3; ++c) {
      const int i = 3 * k + c;
      const double standardised = k == 0 ? 0.0 : (kPose[k][c] - kMean[i]) / kSigma[i];
      EXPECT_NEAR(residuals[i], 2.0 * standardised, 1e-12) << i;
      EXPECT_NEAR(weighted[i], std::sqrt(weights[k]) * standardised, 1e-12) << i;
    }
  }
  expectJacobiansMatchDifferences(*uniform, kPose);
  expectJacobiansMatchDifferences(*per_joint, kPose);
  EXPECT_THAT(testing::errorMessage([&] { delete makePosePriorCost(prior, Eigen::Vector2d(1, 1)); }),
              ::testing::HasSubstr("expected 3 finite joint weights >= 0, got 2"));
  EXPECT_THAT(testing::errorMessage([&] { delete makePosePriorCost(prior, Eigen::Vector3d(1, -1, 1)); }),
              ::testing::HasSubstr("finite joint weights >= 0"));
}

TEST(PriorCosts, CorrelatedPosePriorSquaresToTheMahalanobisDistance) {
  // A full covariance on joints 1 and 2 (root rows and columns ignored): |r|^2 is
  // w (p - mu)^T Sigma^-1 (p - mu) over the non-root values, Sigma^-1 by a dense inverse here.
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(9, 9);
  for (int i = 3; i < 9; ++i) {
    for (int j = 3; j < 9; ++j) a(i, j) += 0.1 * std::sin(1.0 + i + 2.0 * j);
  }
  const Eigen::MatrixXd covariance = 0.05 * a * a.transpose();
  const GaussianPosePrior prior = GaussianPosePrior::fromCovariance(kMean, covariance);
  const std::unique_ptr<ceres::CostFunction> cost(makePosePriorCost(prior, 3.0));
  const Eigen::VectorXd residuals = evaluate(*cost, kPose);
  Eigen::VectorXd offset(6);
  for (int i = 0; i < 6; ++i) offset[i] = kPose[1 + i / 3][i % 3] - kMean[3 + i];
  const double expected = 3.0 * offset.dot(covariance.bottomRightCorner(6, 6).inverse() * offset);
  EXPECT_NEAR(residuals.squaredNorm(), expected, 1e-10 * expected);
  EXPECT_NEAR(residuals.head(3).norm(), 0.0, 1e-15);
  expectJacobiansMatchDifferences(*cost, kPose);
}

TEST(PriorCosts, JointLimitCostIsTheExcessAlongTheJointsFrame) {
  // Joint 1's frame turned 30 degrees about z; its box [-0.2, 0.5] x [-0.1, 0.1] x [0, 0.3].
  std::vector<Eigen::Matrix3d> frames(2, Eigen::Matrix3d::Identity());
  frames[1] = Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::VectorXd lower(6), upper(6);
  lower << -1, -1, -1, -0.2, -0.1, 0.0;
  upper << 1, 1, 1, 0.5, 0.1, 0.3;
  const JointLimits limits(frames, lower, upper);
  const std::unique_ptr<ceres::CostFunction> cost(makeJointLimitCost(limits, 1, 4.0));
  ASSERT_EQ(cost->num_residuals(), 3);
  ASSERT_THAT(cost->parameter_block_sizes(), ::testing::ElementsAre(3));
  // Inside the box: no cost.
  const Eigen::Vector3d inside = frames[1] * Eigen::Vector3d(0.1, 0.05, 0.2);
  EXPECT_EQ(evaluate(*cost, {{inside[0], inside[1], inside[2]}}).norm(), 0.0);
  // Along the frame's axes (0.8, -0.3, 0.1): 0.3 above the first upper bound, 0.2 below the
  // second lower bound, the third inside; residuals 2 * (0.3, -0.2, 0).
  const Eigen::Vector3d outside = frames[1] * Eigen::Vector3d(0.8, -0.3, 0.1);
  const std::vector<std::vector<double>> block = {{outside[0], outside[1], outside[2]}};
  EXPECT_LT((evaluate(*cost, block) - Eigen::Vector3d(0.6, -0.4, 0.0)).cwiseAbs().maxCoeff(), 1e-12);
  expectJacobiansMatchDifferences(*cost, block);
}

}  // namespace
}  // namespace humanfit
