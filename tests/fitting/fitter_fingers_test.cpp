// The fitter's fingers stage (FitStageOptions::fit_fingers) on virtual scans of the default
// model whose finger joints are posed at random (N(0, 0.2 rad) per value): started from the
// true body with the fingers at rest, it recovers them from a dense scan and leaves them
// alone on a coarse one.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "humanfit/core/error.h"
#include "humanfit/fitting/fitter.h"
#include "humanfit/fitting/pose_corpus.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "test_support/default_model_body.h"
#include "test_support/default_model_test.h"
#include "test_support/error_message.h"

namespace humanfit {
namespace {

using testing::defaultModel;
using testing::defaultModelMesh;
using ::testing::HasSubstr;
using ::testing::Not;

BodyParameters bodyWithPosedFingers(uint64_t seed) {
  RandomBodyOptions options;
  options.finger_standard_deviation = 0.2;
  return randomPlausibleBody(defaultModel(), seed, options);
}

BodyParameters withFingersAtRest(BodyParameters body) {
  for (int k = 1; k < defaultModel().numJoints(); ++k) {
    if (isFingerJoint(defaultModel().joint_names[k])) body.pose.segment<3>(3 * k).setZero();
  }
  return body;
}

// Mean distance over the vertices that move with a hand or a finger, metres.
double meanHandError(const TriangleMesh& fitted, const TriangleMesh& truth) {
  const std::vector<bool> hand = handVertices(defaultModel());
  double sum = 0.0;
  int count = 0;
  for (int v = 0; v < defaultModel().numVertices(); ++v) {
    if (!hand[v]) continue;
    sum += (fitted.vertices.row(v) - truth.vertices.row(v)).norm();
    ++count;
  }
  return sum / count;
}

// Only the default fitter's fingers stage, from `start`.
FitResult fitFingersOnly(const BodyParameters& truth, const BodyParameters& start, int scan_points,
                         int max_points_per_hand = FitOptions().finger_max_scan_points) {
  VirtualScanOptions scan;
  scan.num_points = scan_points;
  scan.noise_mm = 2.0;
  scan.seed = 5;
  FitInput input;
  input.points = virtualScanOfBody(defaultModel(), truth, scan).cloud.points;
  input.initial = start;
  FitOptions options;
  options.stages = {options.stages.back()};
  options.finger_max_scan_points = max_points_per_hand;
  EXPECT_TRUE(options.stages[0].fit_fingers);
  return Fitter(defaultModel(), options).fit(input);
}

using FitterFingers = testing::DefaultModelTest;

TEST_F(FitterFingers, RecoversPosedFingersFromADenseScan) {
  const BodyParameters truth = bodyWithPosedFingers(1);
  const BodyParameters start = withFingersAtRest(truth);
  const TriangleMesh true_mesh = defaultModelMesh(truth);
  const double start_error = meanHandError(defaultModelMesh(start), true_mesh);
  const FitResult fit = fitFingersOnly(truth, start, 30000);
  ASSERT_EQ(fit.stages.size(), 1u);
  EXPECT_THAT(fit.stages[0].detail, HasSubstr("hand_l fitted"));
  EXPECT_THAT(fit.stages[0].detail, HasSubstr("hand_r fitted"));
  // Measured: 9.4 mm at the start, 3.3 mm after the stage (2 mm noise on the scan). Not
  // every body gets there: seed 3 stops at 5.7 mm (bench_fit_accuracy's fingers scenario
  // gives the spread over bodies).
  EXPECT_GT(start_error, 0.008);
  EXPECT_LT(meanHandError(fit.mesh, true_mesh), 0.004);
}

TEST_F(FitterFingers, ADenseScanGivesEachHandAtMostItsShareOfPoints) {
  // The dense scan above, each hand's scan points within reach (about 700) strided to 300.
  const BodyParameters truth = bodyWithPosedFingers(1);
  const TriangleMesh true_mesh = defaultModelMesh(truth);
  const FitResult fit = fitFingersOnly(truth, withFingersAtRest(truth), 30000, 300);
  ASSERT_EQ(fit.stages.size(), 1u);
  EXPECT_THAT(fit.stages[0].detail, HasSubstr("hand_l: 300 of its "));
  EXPECT_THAT(fit.stages[0].detail, HasSubstr("hand_r: 300 of its "));
  EXPECT_LT(meanHandError(fit.mesh, true_mesh), 0.0045);
  // The default share takes every point of this scan.
  EXPECT_THAT(fitFingersOnly(truth, withFingersAtRest(truth), 30000).stages[0].detail, Not(HasSubstr(" used")));
}

TEST_F(FitterFingers, HoldsTheFingersOnACoarseScan) {
  const BodyParameters truth = bodyWithPosedFingers(3);
  const BodyParameters start = withFingersAtRest(truth);
  const FitResult fit = fitFingersOnly(truth, start, 4000);
  ASSERT_EQ(fit.stages.size(), 1u);
  EXPECT_THAT(fit.stages[0].detail, HasSubstr("hand_l held ("));
  EXPECT_THAT(fit.stages[0].detail, HasSubstr("fewer than 300"));
  EXPECT_EQ(fit.stages[0].iterations, 0);
  EXPECT_EQ(fit.parameters.pose, start.pose);
}

TEST_F(FitterFingers, RefusesANegativePointThreshold) {
  FitOptions options;
  options.finger_min_scan_points = -1;
  EXPECT_THAT(testing::errorMessage([&] { Fitter(defaultModel(), options); }),
              HasSubstr("finger_min_scan_points must be >= 0"));
  options = FitOptions();
  options.finger_max_scan_points = -1;
  EXPECT_THAT(testing::errorMessage([&] { Fitter(defaultModel(), options); }),
              HasSubstr("finger_max_scan_points must be >= 0"));
}

using RandomBody = testing::DefaultModelTest;

TEST_F(RandomBody, FingerDeviationPosesOnlyTheFingers) {
  RandomBodyOptions options;
  const BodyParameters plain = randomPlausibleBody(defaultModel(), 3, options);
  const BodyParameters fingers = bodyWithPosedFingers(3);
  double finger_spread = 0.0;
  int finger_values = 0;
  for (int k = 0; k < defaultModel().numJoints(); ++k) {
    const Eigen::Vector3d value = fingers.pose.segment<3>(3 * k);
    if (!isFingerJoint(defaultModel().joint_names[k])) {
      EXPECT_EQ(value, plain.pose.segment<3>(3 * k)) << defaultModel().joint_names[k];
      continue;
    }
    finger_spread += value.squaredNorm();
    finger_values += 3;
  }
  EXPECT_EQ(fingers.shape, plain.shape);
  // The sample standard deviation of 90 draws of N(0, 0.2^2) lies within 0.16..0.24 with
  // probability above 99.9%.
  EXPECT_NEAR(std::sqrt(finger_spread / finger_values), 0.2, 0.04);
}

}  // namespace
}  // namespace humanfit
