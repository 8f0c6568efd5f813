// The fitter's modes on virtual scans (fitting/virtual_scanner.h) of random plausible
// bodies (fitting/random_body.h; body seed = scanner seed, stated per test), fitted with
// the default FitOptions plus the mode's switch:
//   depth views  four ray-cast views with holes, and one partial view (FitOptions::partial)
//   landmarks    a few true vertex positions rescue a fit started badly
//   outliers     20% outliers (FitOptions::outliers) against the same scan without them
// Errors are mean distances between fitted and true vertices. On a depth scan only the
// "seen" vertices count: true vertices within 1 cm of some surface point of the scan (the
// rest, e.g. the soles, the top of the head and the inner thighs in a ring of cameras at
// chest height, are only constrained by the model and its priors).
#include <gtest/gtest.h>

#include <vector>

#include "humanfit/bodymodel/model_io.h"
#include "humanfit/fitting/fitter.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "test_support/default_model_test.h"

namespace humanfit {
namespace {

const BodyModel& defaultModel() {
  static const BodyModel model = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  return model;
}

// 2 mm noise, small depth images (a few thousand points per scan keep each fit short).
VirtualScanOptions scanOptions(ScanMode mode, uint64_t seed) {
  VirtualScanOptions options;
  options.mode = mode;
  options.noise_mm = 2.0;
  options.seed = seed;
  options.num_points = 4000;
  options.image_width = 160;
  options.image_height = 120;
  return options;
}

// The scan's points (outliers included) as fit input.
FitInput inputOf(const VirtualScan& scan) {
  FitInput input;
  input.points = scan.cloud.points;
  return input;
}

// Mean distance between fitted and true vertices over `vertices` (all when empty).
double vertexError(const BodyParameters& truth, const FitResult& fit, const std::vector<int>& vertices = {}) {
  const Points expected = posedMesh(defaultModel(), truth).vertices;
  const Eigen::VectorXd distances = (fit.mesh.vertices - expected).rowwise().norm();
  if (vertices.empty()) return distances.mean();
  double sum = 0.0;
  for (int v : vertices) sum += distances[v];
  return sum / static_cast<double>(vertices.size());
}

using FitterModesTest = testing::DefaultModelTest;

TEST_F(FitterModesTest, FourDepthViewsWithHolesFitTheSeenSurfaceWithinOneCentimetre) {
  const BodyParameters truth = randomPlausibleBody(defaultModel(), 31);
  VirtualScanOptions options = scanOptions(ScanMode::DepthViews, 31);
  options.num_views = 4;
  options.num_holes = 6;
  const VirtualScan scan = virtualScanOfBody(defaultModel(), truth, options);
  const std::vector<int> seen = scan.seenSurfaceVertices();
  const FitResult fit = Fitter(defaultModel()).fit(inputOf(scan));
  const double error = vertexError(truth, fit, seen);
  std::cout << scan.numPoints() << " points, " << seen.size() << " of " << defaultModel().numVertices()
            << " vertices seen; vertex error " << 1000 * error << " mm seen, " << 1000 * vertexError(truth, fit)
            << " mm all\n";
  EXPECT_GT(seen.size(), defaultModel().numVertices() / 2u);
  EXPECT_LT(error, 0.010);
}

TEST_F(FitterModesTest, ASinglePartialViewFitsTheSeenSideWithinTwoCentimetres) {
  RandomBodyOptions body_options;
  body_options.random_heading = false;  // facing the camera (view 0 looks at the front)
  const BodyParameters truth = randomPlausibleBody(defaultModel(), 32, body_options);
  VirtualScanOptions options = scanOptions(ScanMode::DepthViews, 32);
  options.partial = true;
  options.image_width = 240;
  options.image_height = 180;
  const VirtualScan scan = virtualScanOfBody(defaultModel(), truth, options);
  const std::vector<int> seen = scan.seenSurfaceVertices();
  FitOptions fit_options;
  fit_options.partial = true;
  const FitResult fit = Fitter(defaultModel(), fit_options).fit(inputOf(scan));
  const double error = vertexError(truth, fit, seen);
  std::cout << scan.numPoints() << " points, " << seen.size() << " vertices seen; vertex error " << 1000 * error
            << " mm seen, " << 1000 * vertexError(truth, fit) << " mm all\n";
  EXPECT_GT(seen.size(), defaultModel().numVertices() / 5u);
  EXPECT_LT(error, 0.020);
}

TEST_F(FitterModesTest, LandmarksRescueAFitStartedFacingSideways) {
  const BodyModel& model = defaultModel();
  const BodyParameters truth = randomPlausibleBody(model, 33);
  VirtualScanOptions options = scanOptions(ScanMode::SurfaceSamples, 33);
  options.num_points = 2500;  // two fits in this test
  const VirtualScan scan = virtualScanOfBody(model, truth, options);
  // A poor start: the rest pose turned 90 degrees away from the body's heading, 10 cm off.
  BodyParameters start = BodyParameters::restPose(model);
  start.pose[1] = truth.pose[1] + M_PI / 2.0;
  start.translation = truth.translation + Eigen::Vector3d(0.1, 0.0, -0.1);
  FitInput input = inputOf(scan);
  input.initial = start;
  const FitResult without = Fitter(model).fit(input);
  // Six true vertex positions: the extremes of the posed body along each axis (top of the
  // head, soles or toes, hands), as automatic landmarking would find them.
  const Points truth_vertices = posedMesh(model, truth).vertices;
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Index low = 0, high = 0;
    truth_vertices.col(axis).minCoeff(&low);
    truth_vertices.col(axis).maxCoeff(&high);
    input.landmarks[static_cast<int>(low)] = truth_vertices.row(low).transpose();
    input.landmarks[static_cast<int>(high)] = truth_vertices.row(high).transpose();
  }
  const FitResult with = Fitter(model).fit(input);
  const double error_without = vertexError(truth, without), error_with = vertexError(truth, with);
  std::cout << input.landmarks.size() << " landmarks; vertex error " << 1000 * error_without << " mm without, "
            << 1000 * error_with << " mm with\n";
  EXPECT_LT(error_with, 0.8 * error_without);
  EXPECT_LT(error_with, 0.010);
}

TEST_F(FitterModesTest, TwentyPercentOutliersCostAtMostHalfAgainTheCleanError) {
  const BodyParameters truth = randomPlausibleBody(defaultModel(), 34);
  VirtualScanOptions options = scanOptions(ScanMode::SurfaceSamples, 34);
  const VirtualScan clean = virtualScanOfBody(defaultModel(), truth, options);
  options.outlier_fraction = 0.2;
  options.num_points = 5000;  // 4000 surface points, as in the clean scan, plus 1000 outliers
  const VirtualScan noisy = virtualScanOfBody(defaultModel(), truth, options);
  FitOptions fit_options;
  fit_options.outliers = true;
  const Fitter fitter(defaultModel(), fit_options);
  const double clean_error = vertexError(truth, fitter.fit(inputOf(clean)));
  const double noisy_error = vertexError(truth, fitter.fit(inputOf(noisy)));
  std::cout << noisy.num_outliers << " outliers of " << noisy.numPoints() << " points; vertex error "
            << 1000 * clean_error << " mm clean, " << 1000 * noisy_error << " mm with outliers\n";
  EXPECT_EQ(noisy.num_outliers, 1000);
  EXPECT_LT(noisy_error, 1.5 * clean_error);
  // Measured 3.3 mm clean, 3.4 mm with the outliers; 5 mm leaves room for compiler
  // differences and stays under the clean-scan bound of fitter_test.cpp (6 mm).
  EXPECT_LT(clean_error, 0.005);
  EXPECT_LT(noisy_error, 0.005);
}

TEST_F(FitterModesTest, RepeatedFitsWithTheSameThreadsGiveTheSameBody) {
  // Ceres on several threads need not be deterministic; with the fitter's default two
  // threads the fits came out bit-identical (on 1500 points and one thread as well), so
  // the test asks for exact equality. A short schedule on 1000 points from the true
  // heading: the question is reproducibility, not accuracy.
  const BodyParameters truth = randomPlausibleBody(defaultModel(), 35);
  VirtualScanOptions options = scanOptions(ScanMode::SurfaceSamples, 35);
  options.num_points = 1000;
  FitInput input = inputOf(virtualScanOfBody(defaultModel(), truth, options));
  input.initial = BodyParameters::restPose(defaultModel());
  input.initial->pose.head<3>() = truth.pose.head<3>();
  FitOptions fit_options;
  ASSERT_EQ(fit_options.num_threads, 2);
  FitStageOptions rigid;
  rigid.name = "rigid";
  rigid.iterations = 4;
  rigid.refresh_every = 2;
  rigid.max_points = 1000;
  FitStageOptions pose_shape;
  pose_shape.name = "pose+shape";
  pose_shape.fit_pose = pose_shape.fit_shape = true;
  pose_shape.iterations = 8;
  pose_shape.refresh_every = 4;
  pose_shape.prior_scale = 10.0;
  pose_shape.max_points = 1000;
  fit_options.stages = {rigid, pose_shape};
  const Fitter fitter(defaultModel(), fit_options);
  const FitResult first = fitter.fit(input), second = fitter.fit(input);
  EXPECT_GT(first.stages.back().iterations, 1);
  EXPECT_EQ(first.parameters.pose, second.parameters.pose);
  EXPECT_EQ(first.parameters.shape, second.parameters.shape);
  EXPECT_EQ(first.parameters.translation, second.parameters.translation);
  EXPECT_EQ(first.mesh.vertices, second.mesh.vertices);
  EXPECT_EQ(first.residual_distances, second.residual_distances);
}

}  // namespace
}  // namespace humanfit
