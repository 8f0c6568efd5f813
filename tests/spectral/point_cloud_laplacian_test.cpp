// The point-cloud Laplacian (Sharp and Crane 2020 local Delaunay 1-rings): spectrum on
// random samples of the unit sphere and of a flat rectangle against the analytic one,
// structure of L and M, input errors, and a SpectralShape built from a point cloud.
#include "humanfit/spectral/point_cloud_laplacian.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "humanfit/spectral/eigenpairs.h"
#include "humanfit/spectral/spectral_shape.h"
#include "test_support/error_message.h"

namespace humanfit {
namespace {

using testing::errorMessage;
using ::testing::HasSubstr;

// `count` points uniform on the unit sphere (normalised Gaussians), seeded.
PointCloud sphereCloud(int count, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<double> normal(0, 1);
  PointCloud cloud;
  cloud.points.resize(count, 3);
  for (int i = 0; i < count; ++i) {
    Eigen::Vector3d p(normal(random), normal(random), normal(random));
    cloud.points.row(i) = p.normalized().transpose();
  }
  return cloud;
}

// `count` points uniform on [0, width] x [0, height] x {0}, seeded.
PointCloud rectangleCloud(int count, double width, double height, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> uniform(0, 1);
  PointCloud cloud;
  cloud.points.resize(count, 3);
  for (int i = 0; i < count; ++i) cloud.points.row(i) << width * uniform(random), height * uniform(random), 0.0;
  return cloud;
}

std::vector<double> sphereEigenvalues(int count) {
  std::vector<double> values;
  for (int l = 0; static_cast<int>(values.size()) < count; ++l) {
    for (int m = 0; m < 2 * l + 1; ++m) values.push_back(l * (l + 1.0));
  }
  values.resize(count);
  return values;
}

double maxRelativeError(const Eigen::VectorXd& computed, const std::vector<double>& analytic) {
  double worst = 0;
  for (std::size_t i = 1; i < analytic.size(); ++i) worst = std::max(worst, std::abs(computed[i] / analytic[i] - 1));
  return worst;
}

void expectLaplacianStructure(const PointCloudOperators& operators) {
  const SparseMatrix& laplacian = operators.laplacian;
  const int n = static_cast<int>(laplacian.rows());
  ASSERT_EQ(laplacian.cols(), n);
  const SparseMatrix transpose = laplacian.transpose();
  EXPECT_LT((laplacian - transpose).norm(), 1e-12 * laplacian.norm());
  const Eigen::VectorXd row_sums = laplacian * Eigen::VectorXd::Ones(n);
  EXPECT_LT(row_sums.cwiseAbs().maxCoeff(), 1e-10 * laplacian.diagonal().maxCoeff());
  // PSD: L + eps I has a Cholesky factorisation with positive pivots.
  SparseMatrix shifted = laplacian;
  for (int i = 0; i < n; ++i) shifted.coeffRef(i, i) += 1e-9 * laplacian.diagonal().mean();
  Eigen::SimplicialLDLT<SparseMatrix> factorization(shifted);
  ASSERT_EQ(factorization.info(), Eigen::Success);
  EXPECT_GT(factorization.vectorD().minCoeff(), 0.0);
  // Random quadratic forms are non-negative.
  std::mt19937 random(3);
  std::normal_distribution<double> normal(0, 1);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd x(n);
    for (int i = 0; i < n; ++i) x[i] = normal(random);
    EXPECT_GE(x.dot(laplacian * x), 0.0);
  }
  EXPECT_EQ(operators.mass.nonZeros(), n);  // diagonal
  EXPECT_GT(operators.mass.diagonal().minCoeff(), 0.0);
}

TEST(PointCloudLaplacian, UnitSphereSpectrumMatchesSphericalHarmonics) {
  const PointCloud cloud = sphereCloud(6000, 11);
  const PointCloudOperators operators = pointCloudLaplacian(cloud);
  expectLaplacianStructure(operators);
  EXPECT_NEAR(operators.mass.sum(), 4 * M_PI, 0.02 * 4 * M_PI);
  EigenpairOptions options;
  options.count = 25;
  const Eigenbasis basis = laplacianEigenpairs(operators.laplacian, operators.mass, options);
  const std::vector<double> analytic = sphereEigenvalues(25);
  EXPECT_NEAR(basis.eigenvalues[0], 0.0, 1e-8);
  const double worst15 = maxRelativeError(basis.eigenvalues.head(16), {analytic.begin(), analytic.begin() + 16});
  const double worst25 = maxRelativeError(basis.eigenvalues, analytic);
  std::printf(
      "sphere cloud (6000 points, k=30): area %.4f (4 pi = %.4f), eigenvalues 1..15 max relative error "
      "%.3g%%, 1..24 %.3g%%; %d triangles, %d negative-weight edges\n",
      operators.mass.sum(), 4 * M_PI, 100 * worst15, 100 * worst25, operators.summary.local_triangles,
      operators.summary.negative_weight_edges);
  EXPECT_LT(worst15, 0.05);
  EXPECT_LT(worst25, 0.05);
}

TEST(PointCloudLaplacian, GivenNormalsGiveTheSameSpectrumAsPca) {
  PointCloud cloud = sphereCloud(3000, 5);
  cloud.normals = cloud.points;  // exact normals of the unit sphere
  const PointCloudOperators with_normals = pointCloudLaplacian(cloud);
  for (int i = 0; i < cloud.numPoints(); ++i) {
    EXPECT_NEAR(with_normals.normals.row(i).dot(cloud.points.row(i)), 1.0, 1e-12);
  }
  PointCloudLaplacianOptions pca;
  pca.use_normals = false;
  const PointCloudOperators with_pca = pointCloudLaplacian(cloud, pca);
  double worst_angle = 0;
  for (int i = 0; i < cloud.numPoints(); ++i) {
    worst_angle =
        std::max(worst_angle, std::acos(std::min(1.0, std::abs(with_pca.normals.row(i).dot(cloud.points.row(i))))));
  }
  EXPECT_LT(worst_angle * 180 / M_PI, 5.0);  // PCA of 31 random points on a unit sphere: 3.5 degrees measured
  EigenpairOptions options;
  options.count = 16;
  const Eigenbasis a = laplacianEigenpairs(with_normals.laplacian, with_normals.mass, options);
  const Eigenbasis b = laplacianEigenpairs(with_pca.laplacian, with_pca.mass, options);
  EXPECT_LT(maxRelativeError(a.eigenvalues, sphereEigenvalues(16)), 0.05);
  EXPECT_LT(maxRelativeError(b.eigenvalues, sphereEigenvalues(16)), 0.05);
}

TEST(PointCloudLaplacian, FlatRectangleMatchesNeumannEigenvalues) {
  const double width = 1.0, height = 0.6;
  const PointCloud cloud = rectangleCloud(5000, width, height, 21);
  const PointCloudOperators operators = pointCloudLaplacian(cloud);
  expectLaplacianStructure(operators);
  // Border: the hull's slivers are dropped, so the area is slightly below width * height.
  EXPECT_NEAR(operators.mass.sum(), width * height, 0.03 * width * height);
  std::vector<double> analytic;
  for (int m = 0; m < 12; ++m) {
    for (int n = 0; n < 12; ++n)
      analytic.push_back(M_PI * M_PI * (m * m / (width * width) + n * n / (height * height)));
  }
  std::sort(analytic.begin(), analytic.end());
  analytic.resize(15);
  EigenpairOptions options;
  options.count = 15;
  const Eigenbasis basis = laplacianEigenpairs(operators.laplacian, operators.mass, options);
  const double worst = maxRelativeError(basis.eigenvalues, analytic);
  std::printf("rectangle cloud (5000 points, k=30): area %.4f (%.4f), eigenvalues 1..14 max relative error %.3g%%\n",
              operators.mass.sum(), width * height, 100 * worst);
  EXPECT_LT(worst, 0.05);
}

TEST(PointCloudLaplacian, WeightedSoupWithUnitWeightsIsTheMeshLaplacian) {
  TriangleMesh mesh;
  mesh.vertices.resize(5, 3);
  mesh.vertices << 0, 0, 0, 1, 0, 0.1, 1, 1, 0, 0, 1, -0.2, 0.4, 0.5, 0.3;
  mesh.faces.resize(4, 3);
  mesh.faces << 0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4;
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(4);
  EXPECT_LT((weightedCotangentLaplacian(mesh.vertices, mesh.faces, ones, 1e-12) - cotangentLaplacian(mesh)).norm(),
            1e-12);
  EXPECT_LT((weightedBarycentricMass(mesh.vertices, mesh.faces, ones, 1e-12) - massMatrix(mesh, MassType::Barycentric))
                .norm(),
            1e-12);
  const Eigen::VectorXd halves = Eigen::VectorXd::Constant(4, 0.5);
  EXPECT_LT(
      (weightedCotangentLaplacian(mesh.vertices, mesh.faces, halves, 1e-12) - 0.5 * cotangentLaplacian(mesh)).norm(),
      1e-12);
  EXPECT_THAT(errorMessage([&] { weightedCotangentLaplacian(mesh.vertices, mesh.faces, Eigen::VectorXd(3), 0); }),
              HasSubstr("4 triangles but 3 weights"));
}

TEST(PointCloudLaplacian, RefusesBadInput) {
  PointCloud few = sphereCloud(30, 1);
  EXPECT_THAT(errorMessage([&] { pointCloudLaplacian(few); }),
              HasSubstr("the cloud has 30 points, fewer than neighbors + 1 = 31"));
  PointCloud bad = sphereCloud(200, 1);
  bad.points(17, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(errorMessage([&] { pointCloudLaplacian(bad); }), HasSubstr("point 17 has a non-finite coordinate"));
  PointCloud wrong_normals = sphereCloud(200, 1);
  wrong_normals.normals = wrong_normals.points.topRows(199);
  EXPECT_THAT(errorMessage([&] { pointCloudLaplacian(wrong_normals); }),
              HasSubstr("the cloud has 200 points but 199 normals"));
  PointCloud zero_normal = sphereCloud(200, 1);
  zero_normal.normals = zero_normal.points;
  zero_normal.normals.row(5).setZero();
  EXPECT_THAT(errorMessage([&] { pointCloudLaplacian(zero_normal); }), HasSubstr("normal 5 is not finite or is zero"));
  PointCloudLaplacianOptions options;
  options.neighbors = 2;
  EXPECT_THAT(errorMessage([&] { pointCloudLaplacian(sphereCloud(200, 1), options); }),
              HasSubstr("neighbors is 2; use 4..256"));
  // Wrong-size normals are ignored when use_normals is off.
  options = {};
  options.use_normals = false;
  EXPECT_NO_THROW(pointCloudLaplacian(wrong_normals, options));
}

TEST(PointCloudLaplacian, SpectralShapeFromPointCloud) {
  const PointCloud cloud = sphereCloud(2000, 8);
  SpectralShape shape = SpectralShape::fromPointCloud(cloud);
  EXPECT_TRUE(shape.isPointCloud());
  EXPECT_EQ(shape.mesh().numFaces(), 0);
  EXPECT_EQ(shape.numVertices(), 2000);
  const PointCloudOperators direct = pointCloudLaplacian(cloud);
  EXPECT_LT((shape.laplacian() - direct.laplacian).norm(), 1e-12 * direct.laplacian.norm());
  EXPECT_NEAR(shape.area(), direct.mass.sum(), 1e-12);
  const Eigenbasis basis = shape.eigenbasis(16);
  EXPECT_LT(maxRelativeError(basis.eigenvalues, sphereEigenvalues(16)), 0.06);
  EXPECT_EQ(shape.pointCloudOperators().summary.local_triangles, direct.summary.local_triangles);
  SpectralShape mesh_shape(TriangleMesh{});
  EXPECT_FALSE(mesh_shape.isPointCloud());
  EXPECT_THAT(errorMessage([&] { mesh_shape.pointCloudOperators(); }), HasSubstr("this shape is a mesh"));
}

}  // namespace
}  // namespace humanfit
