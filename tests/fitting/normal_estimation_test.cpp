// Normal estimation on synthetic surfaces with known normals: accuracy of PCA, robust
// IRLS and LMS under noise and outliers, the per-point outputs, and input errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <iostream>

#include "humanfit/core/error.h"
#include "humanfit/fitting/normal_estimation.h"
#include "synthetic_surfaces.h"

namespace humanfit {
namespace {

using testing::angleErrorsDegrees;
using ::testing::HasSubstr;
using testing::mean;
using testing::SyntheticScan;

NormalEstimationOptions methodOptions(NormalMethod method, int k) {
  NormalEstimationOptions options;
  options.method = method;
  options.k = k;
  return options;
}

double meanError(const SyntheticScan& scan, NormalMethod method, int k) {
  return mean(angleErrorsDegrees(scan, estimateNormals(scan.points, methodOptions(method, k)).normals));
}

TEST(NormalEstimationTest, PcaOnCleanSmoothSurfacesIsUnderOneDegree) {
  const SyntheticScan sphere = testing::sampleSphere(4000);
  // The open cylinder's rims have one-sided neighbourhoods: denser sampling keeps them thin.
  const SyntheticScan cylinder = testing::sampleCylinder(8000);
  const double sphere_error = meanError(sphere, NormalMethod::Pca, 20);
  const double cylinder_error = meanError(cylinder, NormalMethod::Pca, 20);
  std::cout << "clean, k=20, PCA mean error: sphere " << sphere_error << " deg, cylinder " << cylinder_error
            << " deg\n";
  EXPECT_LT(sphere_error, 1.0);
  EXPECT_LT(cylinder_error, 1.0);
}

// Robust IRLS against PCA with 20% near-surface and 10% scattered outliers, k = 30: under
// half of PCA's error at both noise levels (the target), plain at 0.1% noise and
// with two consensus passes (NormalEstimationOptions::consensus_passes) at both. At 0.5% noise the
// near-surface outliers (1% to 5% of the size, i.e. 2 to 10 sigma along the normal) partly
// hide in the noise: plain IRLS (consensus_passes 0) measured 0.61 sphere / 0.65 cylinder,
// and no reweighting of a single neighbourhood got under half (Welsch, Tukey, quantile
// scales, a quadric instead of the plane: 0.51 to 0.77). Two consensus passes measured
// 0.46 / 0.49 there (0.21 / 0.25 at 0.1% noise); PCA of the clean points alone,
// the outliers removed by their labels, gets 0.44 / 0.45.
void expectRobustBeatsPcaWithOutliers(SyntheticScan scan, double noise, const std::string& name) {
  testing::addNoise(scan, noise);
  testing::addNearSurfaceOutliers(scan, 0.2);
  testing::addScatteredOutliers(scan, 0.1);
  const double pca = meanError(scan, NormalMethod::Pca, 30);
  const double robust = meanError(scan, NormalMethod::Robust, 30);
  NormalEstimationOptions consensus = methodOptions(NormalMethod::Robust, 30);
  consensus.consensus_passes = 2;
  const double robust_consensus = mean(angleErrorsDegrees(scan, estimateNormals(scan.points, consensus).normals));
  std::cout << name << ", noise " << noise * 100 << "%, 20%+10% outliers, k=30: PCA " << pca << " deg, robust "
            << robust << " deg (ratio " << robust / pca << "), with 2 consensus passes " << robust_consensus
            << " deg (ratio " << robust_consensus / pca << ")\n";
  if (noise < 0.002) {
    EXPECT_LT(robust, 0.5 * pca) << name;
  }
  EXPECT_LT(robust, 0.7 * pca) << name;
  EXPECT_LT(robust_consensus, 0.5 * pca) << name;
}

TEST(NormalEstimationTest, RobustHalvesThePcaErrorWithNearSurfaceOutliersOnASphere) {
  expectRobustBeatsPcaWithOutliers(testing::sampleSphere(5000), 0.001, "sphere");
  expectRobustBeatsPcaWithOutliers(testing::sampleSphere(5000), 0.005, "sphere");
}

TEST(NormalEstimationTest, RobustHalvesThePcaErrorWithNearSurfaceOutliersOnACylinder) {
  expectRobustBeatsPcaWithOutliers(testing::sampleCylinder(5000), 0.001, "cylinder");
  expectRobustBeatsPcaWithOutliers(testing::sampleCylinder(5000), 0.005, "cylinder");
}

TEST(NormalEstimationTest, OtherRedescendingLossesAndRecenteringAlsoRejectOutliers) {
  SyntheticScan scan = testing::sampleSphere(5000);
  testing::addNoise(scan, 0.001);
  testing::addNearSurfaceOutliers(scan, 0.2);
  testing::addScatteredOutliers(scan, 0.1);
  const double pca = meanError(scan, NormalMethod::Pca, 30);
  for (LossType loss : {LossType::Tukey, LossType::Welsch, LossType::GemanMcClure}) {
    NormalEstimationOptions options = methodOptions(NormalMethod::Robust, 30);
    options.loss = loss;
    options.recenter = loss == LossType::Tukey;
    const double robust = mean(angleErrorsDegrees(scan, estimateNormals(scan.points, options).normals));
    EXPECT_LT(robust, 0.3 * pca) << lossTypeName(loss);
  }
}

TEST(NormalEstimationTest, InlierFlagsSeparateNearSurfaceOutliers) {
  SyntheticScan scan = testing::sampleSphere(5000);
  testing::addNoise(scan, 0.001);
  testing::addNearSurfaceOutliers(scan, 0.2);
  const NormalEstimationResult result = estimateNormals(scan.points, methodOptions(NormalMethod::Robust, 30));
  int clean = 0, clean_inliers = 0, outliers = 0, outlier_inliers = 0;
  for (int i = 0; i < scan.points.rows(); ++i) {
    (scan.clean[i] ? clean : outliers) += 1;
    if (result.inlier[i]) (scan.clean[i] ? clean_inliers : outlier_inliers) += 1;
  }
  std::cout << "inlier flags: " << 100.0 * clean_inliers / clean << "% of clean points, "
            << 100.0 * outlier_inliers / outliers << "% of near-surface outliers\n";
  EXPECT_GT(clean_inliers, 0.9 * clean);
  EXPECT_LT(outlier_inliers, 0.2 * outliers);
  EXPECT_EQ(result.summary.num_inliers, clean_inliers + outlier_inliers);
  // Confidence: planarity, high on the clean sphere points.
  EXPECT_GT(result.confidence.minCoeff(), 0.0);
  EXPECT_LE(result.confidence.maxCoeff(), 1.0);
  EXPECT_GT(result.summary.mean_confidence, 0.9);
  // sigma_noise is estimated from the residuals: about the 0.002 m noise plus curvature.
  EXPECT_GT(result.summary.median_noise_scale, 0.001);
  EXPECT_LT(result.summary.median_noise_scale, 0.006);
}

TEST(NormalEstimationTest, FarFromTheOriginGivesTheSameNormals) {
  const SyntheticScan near_origin = testing::sampleSphere(3000);
  const SyntheticScan far = testing::sampleSphere(3000, Eigen::Vector3d(1e5, -2e5, 3e5));
  const Points near_normals = estimateNormals(near_origin.points, methodOptions(NormalMethod::Pca, 16)).normals;
  const Points far_normals = estimateNormals(far.points, methodOptions(NormalMethod::Pca, 16)).normals;
  const Eigen::VectorXd agreement = (near_normals.cwiseProduct(far_normals)).rowwise().sum().cwiseAbs();
  EXPECT_GT(agreement.minCoeff(), 1.0 - 1e-8);
  EXPECT_LT(mean(angleErrorsDegrees(far, far_normals)), 1.0);
}

TEST(NormalEstimationTest, RadiusNeighbourhoodsAndExplicitScales) {
  const SyntheticScan sphere = testing::sampleSphere(4000);
  NormalEstimationOptions options = methodOptions(NormalMethod::Pca, 10);
  options.radius = 0.15;
  const NormalEstimationResult result = estimateNormals(sphere.points, options);
  EXPECT_LT(mean(angleErrorsDegrees(sphere, result.normals)), 1.0);
  EXPECT_NEAR(result.summary.mean_neighbors, 4000 * (M_PI * 0.15 * 0.15) / (4 * M_PI), 3.0);
  EXPECT_EQ(result.summary.num_radius_fallbacks, 0);
  // A radius too small for any neighbour falls back to the k nearest.
  options.radius = 1e-4;
  const NormalEstimationResult fallback = estimateNormals(sphere.points, options);
  EXPECT_EQ(fallback.summary.num_radius_fallbacks, 4000);
  EXPECT_DOUBLE_EQ(fallback.summary.mean_neighbors, 10.0);
  // Fixed sigma_loc and sigma_noise.
  options = methodOptions(NormalMethod::Robust, 20);
  options.localization_scale = 0.1;
  options.noise_scale = 0.003;
  const NormalEstimationResult fixed = estimateNormals(sphere.points, options);
  EXPECT_LT(mean(angleErrorsDegrees(sphere, fixed.normals)), 1.0);
  EXPECT_EQ(fixed.noise_scale.minCoeff(), 0.003);
  EXPECT_EQ(fixed.noise_scale.maxCoeff(), 0.003);
}

TEST(NormalEstimationTest, DenoisingProjectsPointsTowardTheSurface) {
  SyntheticScan sphere = testing::sampleSphere(4000);
  testing::addNoise(sphere, 0.005);
  NormalEstimationOptions options = methodOptions(NormalMethod::Robust, 30);
  options.denoise = true;
  const NormalEstimationResult result = estimateNormals(sphere.points, options);
  ASSERT_EQ(result.denoised.rows(), 4000);
  const double before = (sphere.points.rowwise().norm().array() - 1.0).abs().mean();
  const double after = (result.denoised.rowwise().norm().array() - 1.0).abs().mean();
  std::cout << "MLS denoising: mean distance to the sphere " << before << " -> " << after << "\n";
  EXPECT_LT(after, 0.5 * before);
  EXPECT_EQ(estimateNormals(sphere.points, methodOptions(NormalMethod::Robust, 30)).denoised.rows(), 0);
}

TEST(NormalEstimationTest, AdaptiveScalesDoNoWorseOnANoisySphere) {
  SyntheticScan sphere = testing::sampleSphere(4000);
  testing::addNoise(sphere, 0.001);
  NormalEstimationOptions options = methodOptions(NormalMethod::Robust, 40);
  const double fixed = mean(angleErrorsDegrees(sphere, estimateNormals(sphere.points, options).normals));
  options.adaptive_scales = true;
  const double adaptive = mean(angleErrorsDegrees(sphere, estimateNormals(sphere.points, options).normals));
  std::cout << "adaptive sigma_loc: " << fixed << " -> " << adaptive << " deg\n";
  EXPECT_LT(adaptive, 1.1 * fixed);
  EXPECT_LT(adaptive, 1.0);
}

TEST(NormalEstimationTest, ResultsDoNotDependOnTheNumberOfThreads) {
  SyntheticScan scan = testing::sampleCylinder(3000);
  testing::addNoise(scan, 0.005);
  NormalEstimationOptions options = methodOptions(NormalMethod::Robust, 16);
  options.num_threads = 1;
  const NormalEstimationResult one = estimateNormals(scan.points, options);
  options.num_threads = 2;
  const NormalEstimationResult two = estimateNormals(scan.points, options);
  EXPECT_TRUE((one.normals.array() == two.normals.array()).all());
  EXPECT_TRUE((one.confidence.array() == two.confidence.array()).all());
}

TEST(NormalEstimationTest, ProgressReachesOne) {
  const SyntheticScan sphere = testing::sampleSphere(1000);
  double last = 0.0;
  std::string stage;
  estimateNormals(sphere.points, methodOptions(NormalMethod::Pca, 10), [&](const std::string& name, double fraction) {
    stage = name;
    last = fraction;
  });
  EXPECT_EQ(stage, "estimating normals");
  EXPECT_EQ(last, 1.0);
}

std::string errorOf(const Points& points, const NormalEstimationOptions& options) {
  try {
    estimateNormals(points, options);
  } catch (const Error& error) {
    return error.what();
  }
  return "no error";
}

TEST(NormalEstimationTest, InvalidInputsAreReported) {
  NormalEstimationOptions options;
  EXPECT_THAT(errorOf(Points(0, 3), options), HasSubstr("empty"));
  Points points = testing::sampleSphere(100).points;
  points(42, 1) = std::nan("");
  EXPECT_THAT(errorOf(points, options), HasSubstr("point 42 has a non-finite coordinate"));
  EXPECT_THAT(errorOf(testing::sampleSphere(15).points, options), HasSubstr("15 points, fewer than k = 20"));
  options.k = 2;
  EXPECT_THAT(errorOf(testing::sampleSphere(100).points, options), HasSubstr("k must be at least 3"));
  options = {};
  options.radius = -1.0;
  EXPECT_THAT(errorOf(testing::sampleSphere(100).points, options), HasSubstr("radius"));
  EXPECT_THAT(errorOf(Points::Zero(2, 3), options), HasSubstr("radius"));
  options = {};
  options.consensus_threshold = 0.0;
  EXPECT_THAT(errorOf(testing::sampleSphere(100).points, options), HasSubstr("consensus_threshold positive"));
  EXPECT_EQ(parseNormalMethod("LMS"), NormalMethod::Lms);
  try {
    parseNormalMethod("svd");
    FAIL();
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), HasSubstr("'svd'; valid names: pca, robust, lms"));
  }
}

}  // namespace
}  // namespace humanfit

namespace humanfit {
namespace {

// Fraction of the clean cube points within 2 edge-spacings of an edge whose normal is off
// by more than 10 degrees.
double edgeFailureFraction(const SyntheticScan& cube, const Points& normals) {
  const double spacing = std::sqrt(6.0 / cube.points.rows());
  int near_edge = 0, failed = 0;
  for (int i = 0; i < cube.points.rows(); ++i) {
    if (!cube.clean[i]) continue;
    const Eigen::Vector3d truth = cube.true_normals.row(i).transpose();
    if (testing::distanceToCubeEdge(cube.points.row(i).transpose(), truth) > 2.0 * spacing) continue;
    ++near_edge;
    failed += std::abs(normals.row(i).dot(truth.transpose())) < std::cos(10.0 * M_PI / 180.0);
  }
  return static_cast<double>(failed) / near_edge;
}

TEST(NormalEstimationTest, LmsKeepsPointsNearCubeEdgesOnTheirOwnSide) {
  for (double noise : {0.001, 0.005}) {
    SyntheticScan cube = testing::sampleCube(6000);
    testing::addNoise(cube, noise);
    const Points pca = estimateNormals(cube.points, methodOptions(NormalMethod::Pca, 30)).normals;
    const Points robust = estimateNormals(cube.points, methodOptions(NormalMethod::Robust, 30)).normals;
    const Points lms = estimateNormals(cube.points, methodOptions(NormalMethod::Lms, 30)).normals;
    const double pca_failures = edgeFailureFraction(cube, pca);
    const double lms_failures = edgeFailureFraction(cube, lms);
    std::cout << "cube, noise " << noise * 100 << "%, k=30, points near edges off by > 10 deg: PCA " << pca_failures
              << ", robust " << edgeFailureFraction(cube, robust) << ", LMS " << lms_failures << "; mean error PCA "
              << mean(angleErrorsDegrees(cube, pca)) << ", robust " << mean(angleErrorsDegrees(cube, robust))
              << ", LMS " << mean(angleErrorsDegrees(cube, lms)) << " deg\n";
    // The target: at most a third of PCA's. Measured: 0.047 vs 0.915 (0.1% noise)
    // and 0.255 vs 0.913 (0.5%: the noise is 16% of the point spacing); 0.058 and 0.403
    // with the median (LMS) scale that let a region grow across the edge.
    EXPECT_LE(lms_failures, pca_failures / 3.0);
  }
}

TEST(NormalEstimationTest, LmsOnACleanSmoothSurfaceIsUnderOneDegree) {
  // Known limitation, measured: with 20% near-surface + 10% scattered outliers on a sphere
  // (0.1% noise, k = 30) LMS is no better than PCA (4.9 vs 4.7 degrees); use robust there.
  SyntheticScan sphere = testing::sampleSphere(4000);
  testing::addNoise(sphere, 0.001);
  const double lms = meanError(sphere, NormalMethod::Lms, 30);
  // Measured 0.70 degrees (0.51 with the median scale: the regions' scale is now the noise,
  // and the curvature over the neighbourhood, 7 sigma here, trims a region to its middle).
  std::cout << "sphere, noise 0.1%, k=30: LMS " << lms << " deg\n";
  EXPECT_LT(lms, 1.0);
}

}  // namespace
}  // namespace humanfit
