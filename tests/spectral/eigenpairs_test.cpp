#include "humanfit/spectral/eigenpairs.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "humanfit/core/error.h"
#include "humanfit/core/mesh_area.h"
#include "humanfit/spectral/spectral_shape.h"
#include "test_meshes.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

constexpr int kCount = 30;

void expectAccurateBasis(const Eigenbasis& basis, const SparseMatrix& laplacian, const SparseMatrix& mass) {
  EXPECT_LT(orthonormalityError(basis.eigenvectors, mass), 1e-8);
  EXPECT_LT(basis.summary.max_orthonormality_error, 1e-8);
  EXPECT_LT(maxRelativeResidual(basis.eigenvalues, basis.eigenvectors, laplacian, mass), 1e-8);
  for (int i = 1; i < basis.size(); ++i) EXPECT_LE(basis.eigenvalues[i - 1], basis.eigenvalues[i]);
}

TEST(LaplacianEigenpairs, UnitSphereMatchesSphericalHarmonics) {
  const TriangleMesh sphere = test::icosphere(4);  // 2562 vertices
  for (MassType type : {MassType::Voronoi, MassType::Full}) {
    const SparseMatrix laplacian = cotangentLaplacian(sphere);
    const SparseMatrix mass = massMatrix(sphere, type);
    EigenpairOptions options;
    options.count = kCount;
    const Eigenbasis basis = laplacianEigenpairs(laplacian, mass, options);
    ASSERT_EQ(basis.size(), kCount);
    expectAccurateBasis(basis, laplacian, mass);
    // l(l+1) with multiplicity 2l+1.
    std::vector<double> analytic;
    for (int l = 0; static_cast<int>(analytic.size()) < kCount; ++l) {
      for (int m = 0; m < 2 * l + 1; ++m) analytic.push_back(l * (l + 1.0));
    }
    EXPECT_NEAR(basis.eigenvalues[0], 0.0, 1e-8);
    double worst = 0;
    for (int i = 1; i < kCount; ++i) worst = std::max(worst, std::abs(basis.eigenvalues[i] / analytic[i] - 1));
    EXPECT_LT(worst, 0.02) << "mass type " << static_cast<int>(type);
    RecordProperty("max_relative_error_" + std::to_string(static_cast<int>(type)), std::to_string(worst));
    std::printf("sphere (mass %d): max relative eigenvalue error %.3g%%, orthonormality %.2g, residual %.2g, %.3f s\n",
                static_cast<int>(type), 100 * worst, basis.summary.max_orthonormality_error,
                basis.summary.max_relative_residual, basis.summary.seconds);
  }
}

TEST(LaplacianEigenpairs, FlatRectangleMatchesNeumannEigenvalues) {
  const double width = 1.0, height = 0.6;
  const TriangleMesh mesh = test::rectangle(width, height, 70, 42);  // 3053 vertices
  const SparseMatrix laplacian = cotangentLaplacian(mesh);
  const SparseMatrix mass = massMatrix(mesh, MassType::Voronoi);
  EigenpairOptions options;
  options.count = kCount;
  const Eigenbasis basis = laplacianEigenpairs(laplacian, mass, options);
  expectAccurateBasis(basis, laplacian, mass);
  std::vector<double> analytic;
  for (int m = 0; m < 20; ++m) {
    for (int n = 0; n < 20; ++n)
      analytic.push_back(M_PI * M_PI * (m * m / (width * width) + n * n / (height * height)));
  }
  std::sort(analytic.begin(), analytic.end());
  double worst = 0;
  for (int i = 1; i < kCount; ++i) worst = std::max(worst, std::abs(basis.eigenvalues[i] / analytic[i] - 1));
  EXPECT_LT(worst, 0.02);
  std::printf("rectangle: max relative eigenvalue error %.3g%%, orthonormality %.2g, residual %.2g, %.3f s\n",
              100 * worst, basis.summary.max_orthonormality_error, basis.summary.max_relative_residual,
              basis.summary.seconds);
}

TEST(LaplacianEigenpairs, SignsAreDeterministic) {
  const TriangleMesh sphere = test::icosphere(2);
  const SparseMatrix laplacian = cotangentLaplacian(sphere);
  const SparseMatrix mass = massMatrix(sphere);
  EigenpairOptions options;
  options.count = 10;
  const Eigenbasis basis = laplacianEigenpairs(laplacian, mass, options);
  for (int i = 0; i < basis.size(); ++i) {
    Eigen::Index largest = 0;
    basis.eigenvectors.col(i).cwiseAbs().maxCoeff(&largest);
    EXPECT_GT(basis.eigenvectors(largest, i), 0.0);
  }
}

TEST(LaplacianEigenpairs, SpectrumSlicesGiveTheSamePairsAsOneRun) {
  // The sphere's eigenvalues come in multiplicities 2l + 1, so slice seams fall next to
  // (or inside) clusters: none may be split, dropped or counted twice.
  const TriangleMesh sphere = test::icosphere(4);  // 2562 vertices
  const SparseMatrix laplacian = cotangentLaplacian(sphere);
  const SparseMatrix mass = massMatrix(sphere, MassType::Voronoi);
  EigenpairOptions options;
  options.count = 120;
  options.slice_size = 0;
  const Eigenbasis single = laplacianEigenpairs(laplacian, mass, options);
  EXPECT_EQ(single.summary.slices, 1);
  for (const int slice_size : {25, 40}) {
    options.slice_size = slice_size;
    const Eigenbasis sliced = laplacianEigenpairs(laplacian, mass, options);
    ASSERT_EQ(sliced.size(), 120);
    EXPECT_GE(sliced.summary.slices, 120 / slice_size) << "slice size " << slice_size;
    expectAccurateBasis(sliced, laplacian, mass);
    double worst = 0;
    for (int i = 1; i < 120; ++i) {
      worst = std::max(worst, std::abs(sliced.eigenvalues[i] - single.eigenvalues[i]) / single.eigenvalues[i]);
    }
    EXPECT_LT(worst, 1e-9) << "slice size " << slice_size;
    // The same subspace: the sliced basis spans each single-run eigenvector (the last
    // cluster may be cut differently by the count, so stop before it: l = 10 starts at 100).
    const Eigen::MatrixXd projection = sliced.eigenvectors.transpose() * (mass * single.eigenvectors.leftCols(100));
    EXPECT_LT((projection.colwise().squaredNorm().array() - 1.0).abs().maxCoeff(), 1e-8);
    std::printf("slice size %d: %d runs, %.3f s (one run %.3f s), max eigenvalue difference %.2g\n", slice_size,
                sliced.summary.slices, sliced.summary.seconds, single.summary.seconds, worst);
  }
}

TEST(LaplacianEigenpairs, ThreeHundredPairsInSlicesMatchOneRun) {
  // The upper count, in slices of the default size, against one run: the same
  // eigenvalues, and an accurate M-orthonormal basis.
  const TriangleMesh mesh = test::rectangle(1.0, 0.7, 80, 56);  // 4617 vertices
  const SparseMatrix laplacian = cotangentLaplacian(mesh);
  const SparseMatrix mass = massMatrix(mesh, MassType::Voronoi);
  EigenpairOptions options;
  options.count = 300;
  const Eigenbasis sliced = laplacianEigenpairs(laplacian, mass, options);
  EXPECT_GE(sliced.summary.slices, 6);
  expectAccurateBasis(sliced, laplacian, mass);
  options.slice_size = 0;
  const Eigenbasis single = laplacianEigenpairs(laplacian, mass, options);
  EXPECT_LT(((sliced.eigenvalues - single.eigenvalues).array().abs() / single.eigenvalues.array().max(1e-9))
                .tail(299)
                .maxCoeff(),
            1e-9);
  std::printf("300 pairs, 4617 vertices: %d slices %.2f s, one run %.2f s\n", sliced.summary.slices,
              sliced.summary.seconds, single.summary.seconds);
}

TEST(LaplacianEigenpairs, RefusesUnreferencedVertexWithItsIndex) {
  TriangleMesh mesh = test::rectangle(1.0, 1.0, 4, 4);
  mesh.vertices.conservativeResize(mesh.numVertices() + 1, 3);
  mesh.vertices.row(mesh.numVertices() - 1) << 5, 5, 5;
  try {
    EigenpairOptions options;
    options.count = 5;
    laplacianEigenpairs(cotangentLaplacian(mesh), massMatrix(mesh), options);
    FAIL();
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), HasSubstr("vertex 25 has mass 0"));
    EXPECT_THAT(error.what(), HasSubstr("referenced by no face"));
  }
}

TEST(LaplacianEigenpairs, ReportsNonConvergenceWithWhatToTry) {
  const TriangleMesh sphere = test::icosphere(3);
  EigenpairOptions options;
  options.count = 20;
  options.subspace_size = 22;
  options.max_iterations = 1;
  try {
    laplacianEigenpairs(cotangentLaplacian(sphere), massMatrix(sphere), options);
    FAIL();
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), HasSubstr("did not converge to 20 eigenpairs within 1 restarts"));
    EXPECT_THAT(error.what(), HasSubstr("subspace_size"));
  }
}

TEST(LaplacianEigenpairs, RejectsBadCounts) {
  const TriangleMesh mesh = test::rectangle(1.0, 1.0, 2, 2);
  EigenpairOptions options;
  options.count = 9;
  EXPECT_THROW(laplacianEigenpairs(cotangentLaplacian(mesh), massMatrix(mesh), options), Error);
  options.count = 0;
  EXPECT_THROW(laplacianEigenpairs(cotangentLaplacian(mesh), massMatrix(mesh), options), Error);
}

TEST(LaplacianEigenpairs, LanczosSubspaceSizeDefaultsRaisesAndCaps) {
  EXPECT_EQ(lanczosSubspaceSize(0, 10, 1000), 42);    // count + 32
  EXPECT_EQ(lanczosSubspaceSize(0, 100, 1000), 201);  // 2 count + 1
  EXPECT_EQ(lanczosSubspaceSize(5, 10, 1000), 12);    // at least count + 2
  EXPECT_EQ(lanczosSubspaceSize(60, 10, 1000), 60);   // as requested
  EXPECT_EQ(lanczosSubspaceSize(0, 10, 30), 30);      // at most #V
}

TEST(SpectralShape, CachesTheBasisAndServesSmallerCounts) {
  SpectralShape shape(test::icosphere(3));
  const Eigenbasis twenty = shape.eigenbasis(20);
  const Eigenbasis ten = shape.eigenbasis(10);
  EXPECT_EQ(shape.eigenbasisComputations(), 1);
  EXPECT_EQ(ten.size(), 10);
  EXPECT_EQ(ten.eigenvectors, twenty.eigenvectors.leftCols(10));
  shape.eigenbasis(25);
  EXPECT_EQ(shape.eigenbasisComputations(), 2);
  EXPECT_NEAR(shape.area(), surfaceArea(shape.mesh()), 1e-12);
}

TEST(EigenbasisCache, KeyedOnTheMeshContent) {
  EigenbasisCache cache;
  TriangleMesh mesh = test::icosphere(2);
  EigenpairOptions options;
  options.count = 8;
  const Eigenbasis first = cache.eigenbasis(mesh, options);
  const Eigenbasis again = cache.eigenbasis(mesh, options);
  EXPECT_EQ(cache.computations(), 1);
  EXPECT_EQ(first.eigenvectors, again.eigenvectors);
  mesh.vertices *= 2.0;  // a different mesh: eigenvalues scale by 1/4
  const Eigenbasis scaled = cache.eigenbasis(mesh, options);
  EXPECT_EQ(cache.computations(), 2);
  EXPECT_NEAR(scaled.eigenvalues[5], first.eigenvalues[5] / 4, 1e-8 * first.eigenvalues[5]);
}

}  // namespace
}  // namespace humanfit
