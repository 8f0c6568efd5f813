#include "humanfit/spectral/functional_map.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numeric>

#include "humanfit/core/error.h"
#include "humanfit/spectral/descriptors.h"
#include "humanfit/spectral/map_conversion.h"
#include "humanfit/spectral/shape_matching.h"
#include "humanfit/spectral/zoomout.h"
#include "test_meshes.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

Eigen::VectorXi identityMap(int n) {
  Eigen::VectorXi map(n);
  std::iota(map.data(), map.data() + n, 0);
  return map;
}

TEST(MapConversion, IdentityRoundTrips) {
  SpectralShape shape(test::rectangle(1.0, 0.6, 30, 18));
  const Eigenbasis basis = shape.eigenbasis(15);
  const Eigen::VectorXi identity = identityMap(shape.numVertices());
  const Eigen::MatrixXd c =
      functionalMapFromPointMap(identity, basis.eigenvectors, shape.mass(), 15, basis.eigenvectors, 10);
  ASSERT_EQ(c.rows(), 15);
  ASSERT_EQ(c.cols(), 10);
  EXPECT_LT((c - Eigen::MatrixXd::Identity(15, 10)).cwiseAbs().maxCoeff(), 1e-10);
  const Eigen::VectorXi back =
      pointMapFromFunctionalMap(Eigen::MatrixXd::Identity(15, 15), basis.eigenvectors, basis.eigenvectors);
  EXPECT_EQ(back, identity);
  Eigen::VectorXi bad = identity;
  bad[3] = shape.numVertices();
  EXPECT_THAT(
      [&] {
        try {
          functionalMapFromPointMap(bad, basis.eigenvectors, shape.mass(), 5, basis.eigenvectors, 5);
        } catch (const Error& error) {
          return std::string(error.what());
        }
        return std::string();
      }(),
      HasSubstr("source vertex 3 maps to 589 but the target has 589 vertices"));
}

// A guess only starts the search: a near guess (the map of a nearby functional map), a
// poor one (every vertex guessed as vertex 0) and none give the same map. A guess of the
// wrong size or out of range is refused.
TEST(MapConversion, AGuessGivesTheSameMap) {
  SpectralShape source(test::rectangle(1.0, 0.6, 30, 18));
  SpectralShape target(test::rectangle(1.0, 0.6, 23, 14));
  const Eigenbasis source_basis = source.eigenbasis(20), target_basis = target.eigenbasis(20);
  Eigen::MatrixXd c = Eigen::MatrixXd::Identity(20, 20);
  c(3, 4) = 0.3;
  c(7, 6) = -0.2;
  Eigen::MatrixXd nearby = c;
  nearby(10, 10) = 0.8;
  const Eigen::VectorXi unguided = pointMapFromFunctionalMap(c, source_basis.eigenvectors, target_basis.eigenvectors);
  const Eigen::VectorXi near_guess =
      pointMapFromFunctionalMap(nearby.topLeftCorner(15, 15), source_basis.eigenvectors, target_basis.eigenvectors);
  ASSERT_NE(near_guess, unguided);
  const Eigen::VectorXi zeros = Eigen::VectorXi::Zero(source.numVertices());
  for (const Eigen::VectorXi* guess : {&near_guess, &zeros}) {
    EXPECT_EQ(pointMapFromFunctionalMap(c, source_basis.eigenvectors, target_basis.eigenvectors, guess), unguided);
  }
  const auto message = [&](const Eigen::VectorXi& guess) {
    try {
      pointMapFromFunctionalMap(c, source_basis.eigenvectors, target_basis.eigenvectors, &guess);
    } catch (const Error& error) {
      return std::string(error.what());
    }
    return std::string();
  };
  EXPECT_THAT(message(Eigen::VectorXi::Zero(5)), HasSubstr("the guess has 5 entries but the source has 589 vertices"));
  Eigen::VectorXi outside = zeros;
  outside[2] = target.numVertices();
  EXPECT_THAT(message(outside), HasSubstr("outside [0, 360)"));
}

TEST(Descriptors, InvariantToEigenvectorSigns) {
  SpectralShape shape(test::icosphere(2));
  Eigenbasis basis = shape.eigenbasis(20);
  const Eigen::MatrixXd hks = heatKernelSignature(basis), wks = waveKernelSignature(basis);
  const Eigen::MatrixXd landmark = landmarkHeatKernelMaps(basis, {3, 17});
  EXPECT_EQ(hks.cols(), 100);
  EXPECT_EQ(landmark.cols(), 200);
  basis.eigenvectors.col(4) *= -1;
  basis.eigenvectors.col(11) *= -1;
  EXPECT_LT((heatKernelSignature(basis) - hks).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((waveKernelSignature(basis) - wks).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((landmarkHeatKernelMaps(basis, {3, 17}) - landmark).cwiseAbs().maxCoeff(), 1e-12);
  // A sphere is homogeneous: the HKS is nearly the same at every vertex.
  const Eigen::RowVectorXd mean = hks.colwise().mean();
  EXPECT_LT(((hks.rowwise() - mean).cwiseAbs().colwise().maxCoeff().array() / mean.array()).maxCoeff(), 0.05);
  EXPECT_THROW(landmarkWaveKernelMaps(basis, {642}), Error);
}

TEST(FunctionalMap, SelfMatchOfARectangleWithOneLandmarkIsTheIdentity) {
  // A 1 x 0.6 rectangle has reflection symmetries; a corner landmark breaks them.
  SpectralShape source(test::rectangle(1.0, 0.6, 30, 18)), target(test::rectangle(1.0, 0.6, 30, 18));
  MatchOptions options;
  options.descriptor_basis_size = 30;
  options.initial_size = 10;
  options.final_size = 30;
  const MatchResult result = matchShapes(source, target, {{0, 0}}, options);
  const Eigen::VectorXi identity = identityMap(source.numVertices());
  EXPECT_EQ((result.point_map.array() != identity.array()).count(), 0);
  EXPECT_LT(result.estimation.descriptor_residual, 1e-6);
  // Without descriptor commutativity the per-row solve gives the same map here.
  options.functional_map.descriptor_commutativity_weight = 0;
  const MatchResult rows = matchShapes(source, target, {{0, 0}}, options);
  EXPECT_EQ((rows.point_map.array() != identity.array()).count(), 0);
}

TEST(FunctionalMap, ErrorsNameTheProblem) {
  SpectralShape shape(test::rectangle(1.0, 0.6, 10, 6));
  const Eigenbasis basis = shape.eigenbasis(12);
  const Eigen::MatrixXd descriptors = waveKernelSignature(basis);
  try {
    estimateFunctionalMap(basis, shape.mass(), shape.area(), descriptors, basis, shape.mass(), shape.area(),
                          descriptors.leftCols(3));
    FAIL();
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), HasSubstr("100 source and 3 target descriptor columns"));
  }
  ZoomOutOptions options;
  options.final_size = 20;
  try {
    zoomOut(Eigen::MatrixXd::Identity(5, 5), basis, shape.mass(), basis, options);
    FAIL();
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), HasSubstr("final_size 20 needs that many eigenpairs, the bases have 12"));
  }
}

}  // namespace
}  // namespace humanfit
