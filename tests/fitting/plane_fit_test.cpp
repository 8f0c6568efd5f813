// The small geometric building blocks of the fitting library: mortonOrder (spatial_order.h),
// the weighted PCA plane (plane_fit.h) and the crease-aware LMS plane (lms_plane_fit.h).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "humanfit/fitting/internal/spatial_order.h"
#include "humanfit/fitting/lms_plane_fit.h"
#include "humanfit/fitting/plane_fit.h"

namespace humanfit {
namespace {

using RowPoints = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

double angleDegrees(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * 180.0 / M_PI;
}

TEST(MortonOrder, CubeCornersComeInZOrderWhateverTheirInputOrder) {
  // Corner (x, y, z) in {0, 1}^3 has Morton rank x + 2 y + 4 z (x the lowest bit).
  const std::vector<int> shuffled = {5, 2, 7, 0, 3, 6, 1, 4};  // input row -> corner rank
  Points corners(8, 3);
  for (int row = 0; row < 8; ++row) {
    const int rank = shuffled[row];
    corners.row(row) << 10.0 + (rank & 1), -3.0 + ((rank >> 1) & 1), 2.0 + ((rank >> 2) & 1);
  }
  const std::vector<int> order = mortonOrder(corners);
  ASSERT_EQ(order.size(), 8u);
  for (int position = 0; position < 8; ++position) EXPECT_EQ(shuffled[order[position]], position) << position;
  EXPECT_TRUE(mortonOrder(Points(0, 3)).empty());
  EXPECT_EQ(mortonOrder(Points::Zero(1, 3)), std::vector<int>{0});
}

TEST(MortonOrder, ConsecutiveEightsOfAGridAreItsTwoByTwoByTwoCells) {
  // A 4 x 4 x 4 grid on [0, 3]^3 in reverse order: the cells 0, 341, 682, 1023 differ in
  // their top two bits, so the curve visits each 2 x 2 x 2 block before the next.
  Points grid(64, 3);
  for (int i = 0; i < 64; ++i) grid.row(63 - i) << i % 4, (i / 4) % 4, i / 16;
  const std::vector<int> order = mortonOrder(grid);
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int> all(64);
  std::iota(all.begin(), all.end(), 0);
  ASSERT_EQ(sorted, all);
  for (int block = 0; block < 8; ++block) {
    Points cell(8, 3);
    for (int k = 0; k < 8; ++k) cell.row(k) = grid.row(order[8 * block + k]);
    const Eigen::RowVector3d low = cell.colwise().minCoeff(), high = cell.colwise().maxCoeff();
    EXPECT_EQ(high - low, Eigen::RowVector3d(1, 1, 1)) << "block " << block;
    for (int c = 0; c < 3; ++c) EXPECT_EQ(std::fmod(low[c], 2.0), 0.0) << "block " << block;
  }
  EXPECT_EQ(grid.row(order[0]), Eigen::RowVector3d(0, 0, 0));
  EXPECT_EQ(grid.row(order[63]), Eigen::RowVector3d(3, 3, 3));
}

TEST(WeightedPlaneFit, KnownCentroidNormalAndEigenvaluesFarFromTheOrigin) {
  // A cross of four points in a tilted plane through c, at +-a along u and +-b along v,
  // with weights 1, plus a far point of weight 0 that must not count.
  const Eigen::Vector3d normal = Eigen::Vector3d(1, 2, 2).normalized();
  const Eigen::Vector3d u = normal.unitOrthogonal(), v = normal.cross(u);
  const Eigen::Vector3d c(1e4, -2e4, 5e3);
  const double a = 0.3, b = 0.1;
  RowPoints points(5, 3);
  points.row(0) = (c + a * u).transpose();
  points.row(1) = (c - a * u).transpose();
  points.row(2) = (c + b * v).transpose();
  points.row(3) = (c - b * v).transpose();
  points.row(4) = (c + 5.0 * normal).transpose();
  Eigen::VectorXd weights(5);
  weights << 1, 1, 1, 1, 0;
  const PlaneFit fit = fitWeightedPlane(points, weights);
  EXPECT_LT((fit.centroid - c).norm(), 1e-9);
  EXPECT_LT(angleDegrees(fit.normal, normal), 1e-6);
  EXPECT_NEAR(fit.normal.norm(), 1.0, 1e-12);
  // Scatter / total weight: 0 across, b^2/2 and a^2/2 in the plane (ascending).
  EXPECT_NEAR(fit.eigenvalues[0], 0.0, 1e-9);
  EXPECT_NEAR(fit.eigenvalues[1], b * b / 2, 1e-9);
  EXPECT_NEAR(fit.eigenvalues[2], a * a / 2, 1e-9);
  EXPECT_NEAR(fit.planarity(), 1.0, 1e-6);
  // Weights move the centroid: weight 3 on point 0 puts it at c + (3a - a) / 6 u.
  weights << 3, 1, 1, 1, 0;
  EXPECT_LT((fitWeightedPlane(points, weights).centroid - (c + a / 3 * u)).norm(), 1e-9);
  // The six points +-e_i are isotropic: planarity 0, every eigenvalue 1/3.
  RowPoints blob(6, 3);
  blob << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  const PlaneFit isotropic = fitWeightedPlane(blob, Eigen::VectorXd::Ones(6));
  EXPECT_LT((isotropic.eigenvalues - Eigen::Vector3d::Constant(1.0 / 3.0)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(isotropic.planarity(), 0.0, 1e-12);
}

// A 21 x 21 grid over [-1, 1]^2 folded along x = 0: the floor z = 0 for x <= 0 and a 45
// degree roof z = x beyond, in coordinates relative to the reference point (x0, 0, z(x0)).
RowPoints foldedNeighbourhood(double x0) {
  RowPoints local(21 * 21, 3);
  const double z0 = std::max(x0, 0.0);
  for (int i = 0; i < 21; ++i) {
    for (int j = 0; j < 21; ++j) {
      const double x = -1.0 + 0.1 * i, y = -1.0 + 0.1 * j;
      local.row(21 * i + j) << x - x0, y, std::max(x, 0.0) - z0;
    }
  }
  return local;
}

TEST(LmsPlaneFit, APointNearACreaseTakesItsOwnSidesPlane) {
  const Eigen::Vector3d floor_normal(0, 0, 1), roof_normal = Eigen::Vector3d(-1, 0, 1).normalized();
  for (double x0 : {-0.15, 0.15}) {
    SCOPED_TRACE(x0);
    const RowPoints local = foldedNeighbourhood(x0);
    const Eigen::VectorXd weights = Eigen::VectorXd::Ones(local.rows());
    std::mt19937 random(3);
    const LmsPlaneFit fit = fitLmsPlane(local, weights, LmsPlaneOptions{}, random);
    const Eigen::Vector3d own = x0 < 0 ? floor_normal : roof_normal;
    // The sides are exact planes: the side's normal to rounding, where the PCA plane of the
    // whole neighbourhood is tilted between them.
    EXPECT_LT(angleDegrees(fit.plane.normal, own), 1e-6);
    EXPECT_GT(angleDegrees(fitWeightedPlane(local, weights).normal, own), 10.0);
    EXPECT_EQ(fit.num_regions, 2);
    // Each side holds 11 columns of 21 points, the crease column x = 0 being on both: it
    // belongs to the side found first, which has 231 points and the other 210.
    EXPECT_TRUE(fit.region_size == 231 || fit.region_size == 210) << fit.region_size;
    EXPECT_EQ((fit.weights.array() > 0).count(), fit.region_size);
  }
}

}  // namespace
}  // namespace humanfit
