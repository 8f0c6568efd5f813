// Gaussian pose prior (Mahalanobis residuals) and joint limits.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/pose_prior.h"
#include "humanfit/core/error.h"
#include "test_support/default_model_test.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

Eigen::MatrixXd randomCovariance(int n, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<double> normal;
  const Eigen::MatrixXd a = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return normal(random); });
  return a * a.transpose() / n + 0.1 * Eigen::MatrixXd::Identity(n, n);
}

TEST(GaussianPosePrior, MahalanobisMatchesDirectFormulaIgnoringRoot) {
  const int n = 12;  // 4 joints
  const Eigen::MatrixXd covariance = randomCovariance(n, 1);
  const Eigen::VectorXd mean = Eigen::VectorXd::LinSpaced(n, -0.3, 0.3);
  const GaussianPosePrior prior = GaussianPosePrior::fromCovariance(mean, covariance);
  Eigen::VectorXd pose = Eigen::VectorXd::LinSpaced(n, 0.5, -0.2);
  const Eigen::VectorXd d = (pose - mean).tail(n - 3);
  const double expected = d.dot(covariance.bottomRightCorner(n - 3, n - 3).inverse() * d);
  EXPECT_NEAR(prior.mahalanobisSquared(pose), expected, 1e-10 * expected);
  pose.head<3>() += Eigen::Vector3d(1, 2, 3);  // the root is free
  EXPECT_NEAR(prior.mahalanobisSquared(pose), expected, 1e-10 * expected);

  std::vector<double> residuals(n);
  prior.residuals(pose.data(), residuals.data());
  EXPECT_NEAR(Eigen::Map<Eigen::VectorXd>(residuals.data(), n).squaredNorm(), expected, 1e-10 * expected);
}

TEST(GaussianPosePrior, VariancesGiveDiagonalPrior) {
  const Eigen::VectorXd mean = Eigen::VectorXd::Zero(6);
  Eigen::VectorXd variances(6);
  variances << 1, 1, 1, 0.25, 4, 1;
  const GaussianPosePrior prior = GaussianPosePrior::fromVariances(mean, variances);
  Eigen::VectorXd pose(6);
  pose << 9, 9, 9, 0.5, 2, -1;
  EXPECT_DOUBLE_EQ(prior.mahalanobisSquared(pose), 0.25 / 0.25 + 4.0 / 4.0 + 1.0);
}

TEST(GaussianPosePrior, RefusesBadInput) {
  EXPECT_THROW(GaussianPosePrior::fromVariances(Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(6)), Error);
  EXPECT_THROW(GaussianPosePrior::fromVariances(Eigen::VectorXd::Zero(5), Eigen::VectorXd::Ones(5)), Error);
  Eigen::MatrixXd not_definite = Eigen::MatrixXd::Identity(6, 6);
  not_definite(4, 4) = -1;
  try {
    GaussianPosePrior::fromCovariance(Eigen::VectorXd::Zero(6), not_definite);
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), HasSubstr("not positive definite"));
  }
}

TEST(JointLimits, ResidualIsDistanceOutsideTheBoxInTheJointFrame) {
  // Joint 1's frame swaps x and y.
  Eigen::Matrix3d swap;
  swap << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  std::vector<Eigen::Matrix3d> frames = {Eigen::Matrix3d::Identity(), swap};
  Eigen::VectorXd lower(6), upper(6);
  lower << -1, -1, -1, 0.0, -0.2, -0.3;
  upper << 1, 1, 1, 2.0, 0.2, 0.3;
  const JointLimits limits(frames, lower, upper);
  Eigen::VectorXd pose(6);
  pose << 0.5, 0, 0, /* joint 1: along frame axes = (y, x, -z) */ 0.5, -0.1, 0.4;
  Eigen::VectorXd outside(6);
  limits.residuals(pose.data(), outside.data());
  // Along axes: (-0.1, 0.5, -0.4): first inside [0, 2]? no: -0.1 < 0 -> -0.1;
  // second 0.5 > 0.2 -> 0.3; third -0.4 < -0.3 -> -0.1.
  EXPECT_NEAR(outside[3], -0.1, 1e-15);
  EXPECT_NEAR(outside[4], 0.3, 1e-15);
  EXPECT_NEAR(outside[5], -0.1, 1e-15);
  EXPECT_EQ(outside.head<3>().norm(), 0.0);
  EXPECT_FALSE(limits.contains(pose));
  pose.tail<3>() << 0.1, 1.0, 0.0;
  EXPECT_TRUE(limits.contains(pose));
  // contains() forgives rounding (1e-12 rad by default), not a real excess. Along the
  // frame's second axis the first pose value is measured; its upper bound is 0.2.
  pose.tail<3>() << 0.2 + 1e-13, 1.0, 0.0;
  EXPECT_TRUE(limits.contains(pose));
  EXPECT_FALSE(limits.contains(pose, 0.0));
  pose.tail<3>() << 0.2 + 1e-9, 1.0, 0.0;
  EXPECT_FALSE(limits.contains(pose));
}

TEST(JointLimits, RefusesInvertedBoundsAndBadFrames) {
  std::vector<Eigen::Matrix3d> frames = {Eigen::Matrix3d::Identity()};
  EXPECT_THROW(JointLimits(frames, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 1)), Error);
  frames[0](0, 0) = 2;
  EXPECT_THROW(JointLimits(frames, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()), Error);
}

// The hand-set defaults on the default model: flexing a knee or an elbow the anatomical
// way is allowed and moves the limb the right way; bending it backwards is not.
using DefaultPoseLimits = testing::DefaultModelTest;

TEST_F(DefaultPoseLimits, HingesBendTheAnatomicalWayOnly) {
  const BodyModel model = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  const JointLimits limits = defaultJointLimits(model);
  const GaussianPosePrior prior = defaultPosePrior(model);
  BodyParameters parameters = BodyParameters::restPose(model);
  EXPECT_TRUE(limits.contains(parameters.pose));
  EXPECT_EQ(prior.mahalanobisSquared(parameters.pose), 0.0);
  const BodyState<double> rest = evaluateBody(model, parameters);

  struct Hinge {
    const char* joint;
    const char* end;
    double forward_sign;
  };
  // Knee flexion moves the foot backwards (-Z); elbow flexion moves the hand forwards (+Z).
  for (const Hinge& hinge : {Hinge{"calf_l", "foot_l", -1}, Hinge{"calf_r", "foot_r", -1},
                             Hinge{"lowerarm_l", "hand_l", 1}, Hinge{"lowerarm_r", "hand_r", 1}}) {
    const int joint = model.jointIndex(hinge.joint), end = model.jointIndex(hinge.end);
    const Eigen::Vector3d flexion_axis = limits.frames()[joint].col(0);
    parameters = BodyParameters::restPose(model);
    parameters.pose.segment<3>(3 * joint) = 1.0 * flexion_axis;
    EXPECT_TRUE(limits.contains(parameters.pose)) << hinge.joint;
    const BodyState<double> flexed = evaluateBody(model, parameters);
    const double moved = flexed.posed_joints(end, 2) - rest.posed_joints(end, 2);
    EXPECT_GT(hinge.forward_sign * moved, 0.05) << hinge.joint << " moved " << moved << " m along Z";
    parameters.pose.segment<3>(3 * joint) = -1.0 * flexion_axis;
    EXPECT_FALSE(limits.contains(parameters.pose)) << hinge.joint << " hyperextended";
    EXPECT_GT(prior.mahalanobisSquared(parameters.pose), 1.0);
  }
}

}  // namespace
}  // namespace humanfit
