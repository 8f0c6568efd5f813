// The fitter on virtual scans of the default model (fitting/virtual_scanner.h: points
// drawn uniformly from the posed surface, 2 mm Gaussian noise along the normal; scanner
// seed = body seed): a random plausible body under an arbitrary rotation about +Y, fitted
// from the rest pose (initial alignment included) with the default FitOptions.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>
#include <regex>

#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/pose_prior.h"
#include "humanfit/core/error.h"
#include "humanfit/fitting/fitter.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "test_support/default_model_test.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

const BodyModel& defaultModel() {
  static const BodyModel model = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  return model;
}

// Limb and trunk joints get N(0, 0.15 rad) per axis; fingers and toes stay at rest (a
// 4000-point scan holds about a hundred points per hand, too few to resolve 15 finger
// joints; the fitter holds them near rest, FitOptions::stiff_joint_prefixes); the root a
// uniform rotation about +Y; betas 0..9 ~ N(0, 1).
BodyParameters randomBody(const BodyModel& model, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  BodyParameters body = BodyParameters::restPose(model);
  body.shape = Eigen::VectorXd::Zero(10);
  for (int k = 0; k < 10; ++k) body.shape[k] = normal(random);
  const std::regex limb("(spine|neck|head|clavicle|upperarm|lowerarm|hand|thigh|calf|foot)_?[0-9lr_]*");
  for (int k = 1; k < model.numJoints(); ++k) {
    if (!std::regex_match(model.joint_names[k], limb)) continue;
    for (int c = 0; c < 3; ++c) body.pose[3 * k + c] = 0.15 * normal(random);
  }
  // Plausible: clamped into the default joint limits (measured in each joint's frame).
  const JointLimits limits = defaultJointLimits(model);
  for (int k = 1; k < model.numJoints(); ++k) {
    Eigen::Vector3d along = limits.frames()[k].transpose() * body.pose.segment<3>(3 * k);
    along = along.cwiseMax(limits.lower().segment<3>(3 * k)).cwiseMin(limits.upper().segment<3>(3 * k));
    body.pose.segment<3>(3 * k) = limits.frames()[k] * along;
  }
  body.pose[1] = angle(random);
  body.translation = Eigen::Vector3d(0.3, -0.1, 0.2);
  return body;
}

struct Scan {
  FitInput input;
  BodyParameters truth;
};

// `count` points (outliers included: outlier_fraction of them, uniform in the body's
// bounding box grown by 25% on every side), 2 mm noise.
Scan syntheticScan(unsigned seed, double outlier_fraction, int count = 4000) {
  Scan scan;
  scan.truth = randomBody(defaultModel(), seed);
  VirtualScanOptions options;
  options.num_points = count;
  options.noise_mm = 2.0;
  options.outlier_fraction = outlier_fraction;
  options.seed = seed;
  scan.input.points = virtualScanOfBody(defaultModel(), scan.truth, options).cloud.points;
  return scan;
}

struct Errors {
  double vertex = 0.0;  // mean vertex distance, metres
  double joint = 0.0;   // mean joint distance, metres
};

Errors fitErrors(const BodyParameters& truth, const FitResult& fit) {
  const BodyModel& model = defaultModel();
  const BodyState<double> expected = evaluateBody(model, truth);
  const BodyState<double> fitted = evaluateBody(model, fit.parameters);
  Errors errors;
  errors.vertex = (fit.mesh.vertices - expected.vertices).rowwise().norm().mean();
  errors.joint = (fitted.posed_joints - expected.posed_joints).rowwise().norm().mean();
  return errors;
}

using FitterTest = testing::DefaultModelTest;

TEST_F(FitterTest, FitsAUniformScanOfARandomBodyWithinTheIssuesBounds) {
  const Scan scan = syntheticScan(101, 0.0);
  const Fitter fitter(defaultModel());
  const FitResult fit = fitter.fit(scan.input);
  const Errors errors = fitErrors(scan.truth, fit);
  std::cout << fit.summary() << "vertex error " << 1000 * errors.vertex << " mm, joint error " << 1000 * errors.joint
            << " mm\n";
  // The issue's vertex bound (measured 2.2 mm; other seeds in the fitter's report). The
  // joints measured 2.3 mm (1.8 mm on an earlier build): 4 mm leaves room for compiler
  // differences.
  EXPECT_LT(errors.vertex, 0.006);
  EXPECT_LT(errors.joint, 0.004);
  ASSERT_EQ(fit.residual_distances.size(), scan.input.points.rows());
  EXPECT_LT(fit.residual_distances.mean(), 0.0025);  // 2 mm noise: mean |N(0, 2 mm)| is 1.6 mm
  ASSERT_EQ(fit.stages.size(), 4u);
  EXPECT_EQ(fit.stages[0].name, "rigid");
  for (int n = 0; n < 3; ++n) {
    EXPECT_GE(fit.stages[n].iterations, 1) << fit.stages[n].name;
    EXPECT_LE(fit.stages[n].final_cost, fit.stages[n].initial_cost) << fit.stages[n].name;
  }
  // 4000 points leave about 90 per hand: the fingers stage holds both.
  EXPECT_EQ(fit.stages[3].name, "fingers");
  EXPECT_EQ(fit.stages[3].iterations, 0);
  EXPECT_THAT(fit.stages[3].detail, HasSubstr("hand_l held"));
  EXPECT_THAT(fit.stages[3].detail, HasSubstr("hand_r held"));
}

TEST_F(FitterTest, TenPercentOutliersCostAtMostHalfAgainTheError) {
  FitOptions options;
  options.outliers = true;
  const Fitter fitter(defaultModel(), options);
  const Scan clean = syntheticScan(202, 0.0, 3000);
  const Scan noisy = syntheticScan(202, 0.1, 3000);
  const Errors clean_errors = fitErrors(clean.truth, fitter.fit(clean.input));
  const FitResult noisy_fit = fitter.fit(noisy.input);
  const Errors noisy_errors = fitErrors(noisy.truth, noisy_fit);
  std::cout << "vertex error " << 1000 * clean_errors.vertex << " mm clean, " << 1000 * noisy_errors.vertex
            << " mm with 10% outliers, " << noisy_fit.isolated_points << " isolated points set aside\n";
  // 300 outliers among 3000 points: most are isolated, the rest lie close to the body.
  EXPECT_GT(noisy_fit.isolated_points, 240);
  EXPECT_LT(noisy_fit.isolated_points, 320);
  EXPECT_EQ(noisy_fit.residual_distances.size(), noisy.input.points.rows());
  EXPECT_LT(clean_errors.vertex, 0.006);
  EXPECT_LT(noisy_errors.vertex, 1.5 * clean_errors.vertex);
  EXPECT_LT(noisy_errors.joint, 1.5 * std::max(clean_errors.joint, 0.002));
}

std::string fitError(const FitInput& input, FitOptions options = {}) {
  try {
    Fitter(defaultModel(), options).fit(input);
  } catch (const Error& error) {
    return error.what();
  }
  return "no error";
}

std::string optionsError(const FitOptions& options) {
  try {
    Fitter(defaultModel(), options);
  } catch (const Error& error) {
    return error.what();
  }
  return "no error";
}

TEST_F(FitterTest, RejectsBadInput) {
  FitInput empty;
  EXPECT_THAT(fitError(empty), HasSubstr("the scan has no points"));
  FitInput with_nan;
  with_nan.points = Points::Zero(5, 3);
  with_nan.points(3, 1) = std::nan("");
  EXPECT_THAT(fitError(with_nan), HasSubstr("scan point 3 is not finite"));
  FitInput huge = syntheticScan(7, 0.0, 500).input;
  huge.points *= 1000.0;
  EXPECT_THAT(fitError(huge), HasSubstr("times as tall as the model"));
  FitInput landmarks = syntheticScan(7, 0.0, 500).input;
  landmarks.landmarks[defaultModel().numVertices()] = Eigen::Vector3d::Zero();
  EXPECT_THAT(fitError(landmarks), HasSubstr("landmark vertex " + std::to_string(defaultModel().numVertices())));
  FitOptions bad_loss_scale;
  bad_loss_scale.scan_to_model.loss_sigma = 0.0;
  EXPECT_THAT(optionsError(bad_loss_scale), HasSubstr("the noise scale sigma must be positive and finite, got 0"));
  FitOptions bad_scale;
  bad_scale.stages[1].final_prior_scale = 0.0;
  EXPECT_THAT(optionsError(bad_scale), HasSubstr("stage 'pose' needs finite prior_scale and final_prior_scale > 0"));
  FitOptions bad_points;
  bad_points.stages[0].max_points = -1;
  EXPECT_THAT(optionsError(bad_points), HasSubstr("stage 'rigid' needs iterations >= 1, refresh_every >= 1 and "
                                                  "max_points >= 0"));
  FitOptions bad_stiff;
  bad_stiff.stiff_joint_prior_weight = -1.0;
  EXPECT_THAT(optionsError(bad_stiff), HasSubstr("prior weights must be finite values >= 0"));
}

}  // namespace
}  // namespace humanfit
