// alignBodyToScan on the default body turned and moved by a known rigid (or similarity)
// transform: the recovered root rotation, translation and scale, and the reversed-facing
// candidate it returns beside the best one.
#include "humanfit/fitting/initial_alignment.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iostream>

#include "humanfit/bodymodel/rotation.h"
#include "test_support/default_model_body.h"
#include "test_support/default_model_test.h"

namespace humanfit {
namespace {

using testing::defaultModel;

Eigen::Matrix3d rootRotation(const BodyParameters& parameters) { return axisAngleToRotation(parameters.pose.data()); }

double angleBetweenDegrees(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / M_PI;
}

// The rest body turned by 130 degrees about a tilted axis (its up axis is not +Y) and
// moved by a metre or so: a scan of its vertices.
BodyParameters turnedBody(double scale) {
  BodyParameters truth = BodyParameters::restPose(defaultModel());
  const Eigen::AngleAxisd turn(130.0 * M_PI / 180.0, Eigen::Vector3d(0.3, 1.0, -0.2).normalized());
  truth.pose.head<3>() = turn.angle() * turn.axis();
  truth.translation = Eigen::Vector3d(0.6, -0.3, 1.1);
  truth.scale = scale;
  return truth;
}

TEST(InitialAlignment, RecoversATiltedTurnAndTheTranslationAndNamesTheReversedCandidate) {
  HUMANFIT_SKIP_WITHOUT_DEFAULT_MODEL();
  const BodyModel& model = defaultModel();
  const BodyParameters truth = turnedBody(1.0);
  const Points scan = posedMesh(model, truth).vertices;
  const InitialAlignment alignment = alignBodyToScan(model, scan, BodyParameters::restPose(model));
  const double rotation_error = angleBetweenDegrees(rootRotation(alignment.parameters), rootRotation(truth));
  const double vertex_error = (posedMesh(model, alignment.parameters).vertices - scan).rowwise().norm().mean();
  const Eigen::Vector3d facing = rootRotation(alignment.parameters) * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d reversed_facing = rootRotation(alignment.reversed) * Eigen::Vector3d::UnitZ();
  const double reversed_angle = std::acos(std::clamp(facing.dot(reversed_facing), -1.0, 1.0)) * 180.0 / M_PI;
  std::cout << "rotation error " << rotation_error << " deg, vertex error " << 1000 * vertex_error << " mm, score "
            << alignment.score << ", reversed " << reversed_angle << " deg away, score " << alignment.reversed_score
            << "\n";
  // Measured 0.46 degrees and 3.6 mm (4 ICP iterations on 1500 points); 1.5 degrees and
  // 8 mm leave room for compiler differences, a wrong facing is tens of degrees off.
  EXPECT_LT(rotation_error, 1.5);
  EXPECT_LT(vertex_error, 0.008);
  EXPECT_NEAR(alignment.parameters.scale, 1.0, 1e-12);  // rigid by default
  // The other-facing candidate faces more than 90 degrees away and scores worse.
  EXPECT_GT(reversed_angle, 90.0);
  EXPECT_GT(alignment.reversed_score, alignment.score);
  EXPECT_TRUE(std::isfinite(alignment.reversed_score));
  // Shape and non-root pose come from the start.
  EXPECT_EQ(alignment.parameters.pose.tail(alignment.parameters.pose.size() - 3),
            BodyParameters::restPose(model).pose.tail(alignment.parameters.pose.size() - 3));
}

TEST(InitialAlignment, FitScaleRecoversTheScale) {
  HUMANFIT_SKIP_WITHOUT_DEFAULT_MODEL();
  const BodyModel& model = defaultModel();
  const BodyParameters truth = turnedBody(1.08);
  const Points scan = posedMesh(model, truth).vertices;
  InitialAlignmentOptions options;
  options.fit_scale = true;
  const InitialAlignment alignment = alignBodyToScan(model, scan, BodyParameters::restPose(model), options);
  const double vertex_error = (posedMesh(model, alignment.parameters).vertices - scan).rowwise().norm().mean();
  std::cout << "scale " << alignment.parameters.scale << ", height ratio " << alignment.height_ratio
            << ", vertex error " << 1000 * vertex_error << " mm\n";
  // Measured scale 1.0807, height ratio 1.0792, 3.9 mm.
  EXPECT_NEAR(alignment.parameters.scale, 1.08, 0.004);
  EXPECT_NEAR(alignment.height_ratio, 1.08, 0.004);
  EXPECT_LT(angleBetweenDegrees(rootRotation(alignment.parameters), rootRotation(truth)), 1.5);
  EXPECT_LT(vertex_error, 0.008);
}

}  // namespace
}  // namespace humanfit
