// Pose priors estimated from example poses, their JSON files, and the joint-limit clamp.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/pose_prior.h"
#include "humanfit/core/error.h"
#include "test_support/default_model_test.h"
#include "test_support/error_message.h"
#include "test_support/temporary_directory.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

const BodyModel& defaultModel() {
  static const BodyModel model = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  return model;
}

TEST(EstimatePosePrior, SampleMeanAndSpreadWithAFloorAndNoRootPrior) {
  // Three samples of 3 joints: value 3 takes 0.1, 0.2, 0.6 (mean 0.3, sample variance
  // ((0.2)^2 + (0.1)^2 + (0.3)^2) / 2 = 0.07); value 4 never moves (floored).
  std::vector<Eigen::VectorXd> poses(3, Eigen::VectorXd::Zero(9));
  poses[0][3] = 0.1;
  poses[1][3] = 0.2;
  poses[2][3] = 0.6;
  for (auto& pose : poses) pose[4] = 0.4;
  for (int i = 0; i < 3; ++i) poses[i][0] = 5.0 * i;  // the root: ignored
  const GaussianPosePrior prior = estimatePosePrior(poses, 0.05);
  EXPECT_NEAR(prior.mean()[3], 0.3, 1e-12);
  EXPECT_NEAR(prior.mean()[4], 0.4, 1e-12);
  EXPECT_EQ(prior.mean()[0], 0.0);
  const Eigen::VectorXd information = prior.squareRootInformation().diagonal();
  EXPECT_NEAR(1.0 / information[3], std::sqrt(0.07), 1e-12);
  EXPECT_NEAR(1.0 / information[4], 0.05, 1e-12);
  EXPECT_EQ(information[0], 0.0);  // the root carries no prior
  // One value off the mean by one standard deviation costs 1.
  Eigen::VectorXd probe = prior.mean();
  probe[3] += std::sqrt(0.07);
  EXPECT_NEAR(prior.mahalanobisSquared(probe), 1.0, 1e-12);
}

TEST(EstimatePosePrior, RefusesTooFewOrUnequalPoses) {
  EXPECT_THAT(testing::errorMessage([] { estimatePosePrior({Eigen::VectorXd::Zero(6)}); }),
              HasSubstr("at least two poses"));
  EXPECT_THAT(testing::errorMessage([] {
                estimatePosePrior({Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(9)});
              }),
              HasSubstr("different sizes"));
  EXPECT_THAT(testing::errorMessage([] {
                estimatePosePrior({Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(6)}, 0.0);
              }),
              HasSubstr("must be positive"));
}

using PosePriorJson = testing::DefaultModelTest;

TEST_F(PosePriorJson, RoundTripKeepsMeanAndSpread) {
  const BodyModel& model = defaultModel();
  std::vector<Eigen::VectorXd> poses;
  for (int i = 0; i < 5; ++i) poses.push_back(Eigen::VectorXd::LinSpaced(3 * model.numJoints(), 0.01 * i, 0.3 * i * i));
  const GaussianPosePrior prior = estimatePosePrior(poses);
  testing::TemporaryDirectory directory;
  const std::string path = (directory.path() / "prior.json").string();
  writePosePriorJson(model, prior, path);
  const GaussianPosePrior read = readPosePriorJson(model, path);
  EXPECT_LT((read.mean() - prior.mean()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((read.squareRootInformation() - prior.squareRootInformation()).cwiseAbs().maxCoeff(), 1e-9);
  // The hand-set default is diagonal, so it can be written too.
  writePosePriorJson(model, defaultPosePrior(model), path);
  EXPECT_LT((readPosePriorJson(model, path).squareRootInformation() - defaultPosePrior(model).squareRootInformation())
                .cwiseAbs()
                .maxCoeff(),
            1e-9);
}

TEST_F(PosePriorJson, RefusesMalformedFiles) {
  const BodyModel& model = defaultModel();
  testing::TemporaryDirectory directory;
  const std::string path = (directory.path() / "prior.json").string();
  writePosePriorJson(model, defaultPosePrior(model), path);
  std::ifstream in(path);
  const nlohmann::json good = nlohmann::json::parse(in);
  const auto error = [&](const nlohmann::json& document) {
    std::ofstream(path) << document.dump();
    return testing::errorMessage([&] { readPosePriorJson(model, path); });
  };
  nlohmann::json document = good;
  document["standard_deviation"]["calf_l"] = {0.1, 0.0, 0.1};
  EXPECT_THAT(error(document), HasSubstr("standard_deviation[\"calf_l\"] must be positive"));
  document = good;
  document["mean"].erase("head");
  EXPECT_THAT(error(document), HasSubstr("mean[\"head\"] is missing"));
  document = good;
  document["mean"]["tail"] = {0, 0, 0};
  EXPECT_THAT(error(document), HasSubstr("names \"tail\", not a non-root joint"));
  document = good;
  document["mean"]["pelvis"] = {0, 0, 0};
  EXPECT_THAT(error(document), HasSubstr("names \"pelvis\", not a non-root joint"));
  document = good;
  document.erase("mean");
  EXPECT_THAT(error(document), HasSubstr("expected an object \"mean\""));
  std::ofstream(path) << "{";
  EXPECT_THAT(testing::errorMessage([&] { readPosePriorJson(model, path); }), HasSubstr("not valid JSON"));
  // A prior with correlations cannot be written as standard deviations.
  const int n = 3 * model.numJoints();
  Eigen::MatrixXd covariance = Eigen::MatrixXd::Identity(n, n);
  covariance(3, 4) = covariance(4, 3) = 0.5;
  EXPECT_THAT(testing::errorMessage([&] {
                writePosePriorJson(model, GaussianPosePrior::fromCovariance(Eigen::VectorXd::Zero(n), covariance),
                                   path);
              }),
              HasSubstr("only a diagonal pose prior"));
}

TEST(JointLimitsClamp, ClampsAlongTheFrameAndReportsTheExcess) {
  // One joint whose frame swaps x and y: the limit [-0.5, 0.5] on the frame's first axis
  // bounds the world y value.
  Eigen::Matrix3d frame;
  frame << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  const JointLimits limits({frame}, Eigen::Vector3d(-0.5, -1, -1), Eigen::Vector3d(0.5, 1, 1));
  const Eigen::Vector3d inside(0.9, 0.2, 0.3);  // along the frame: (0.2, 0.9, -0.3)
  EXPECT_EQ(limits.excess(inside, 0), 0.0);
  EXPECT_TRUE(limits.clampJoint(inside, 0).isApprox(inside));
  const Eigen::Vector3d outside(0.3, 0.8, 0.0);  // along the frame: (0.8, 0.3, 0): 0.3 over
  EXPECT_NEAR(limits.excess(outside, 0), 0.3, 1e-12);
  const Eigen::Vector3d clamped = limits.clampJoint(outside, 0);
  EXPECT_TRUE(clamped.isApprox(Eigen::Vector3d(0.3, 0.5, 0.0)));
  EXPECT_TRUE(limits.contains(limits.clamp(outside)));
  EXPECT_THAT(testing::errorMessage([&] { limits.clamp(Eigen::VectorXd::Zero(6)); }), HasSubstr("pose has 6 values"));
}

}  // namespace
}  // namespace humanfit
