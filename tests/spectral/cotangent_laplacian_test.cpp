#include "humanfit/spectral/cotangent_laplacian.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "humanfit/core/error.h"
#include "humanfit/core/mesh_area.h"
#include "humanfit/spectral/weld_vertices.h"
#include "test_meshes.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

double smallestEigenvalue(const SparseMatrix& matrix) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver{Eigen::MatrixXd(matrix)};
  return solver.eigenvalues()[0];
}

int zeroEigenvalues(const SparseMatrix& laplacian, const SparseMatrix& mass) {
  const Eigen::MatrixXd dense_laplacian(laplacian), dense_mass(mass);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver(dense_laplacian, dense_mass);
  return static_cast<int>((solver.eigenvalues().array().abs() < 1e-9).count());
}

TEST(CotangentLaplacian, SymmetricRowsSumToZeroAndExactOnLinearFunctionsInside) {
  const TriangleMesh mesh = test::rectangle(1.0, 0.5, 8, 5);
  const SparseMatrix laplacian = cotangentLaplacian(mesh);
  EXPECT_LT((Eigen::MatrixXd(laplacian) - Eigen::MatrixXd(laplacian).transpose()).cwiseAbs().maxCoeff(), 1e-14);
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(mesh.numVertices());
  EXPECT_LT((laplacian * ones).cwiseAbs().maxCoeff(), 1e-12);
  // A linear function is harmonic: L x vanishes at interior vertices.
  const Eigen::VectorXd x = mesh.vertices.col(0) + 2.0 * mesh.vertices.col(1);
  const Eigen::VectorXd lx = laplacian * x;
  for (int v = 0; v < mesh.numVertices(); ++v) {
    const double px = mesh.vertices(v, 0), py = mesh.vertices(v, 1);
    if (px > 1e-9 && px < 1 - 1e-9 && py > 1e-9 && py < 0.5 - 1e-9) {
      EXPECT_NEAR(lx[v], 0.0, 1e-12) << v;
    }
  }
  EXPECT_GT(smallestEigenvalue(laplacian), -1e-12);
}

// The one triangle (a, b, c) as a mesh.
TriangleMesh triangle(const Eigen::RowVector3d& a, const Eigen::RowVector3d& b, const Eigen::RowVector3d& c) {
  TriangleMesh mesh;
  mesh.vertices.resize(3, 3);
  mesh.vertices << a, b, c;
  mesh.faces.resize(1, 3);
  mesh.faces << 0, 1, 2;
  return mesh;
}

TEST(CotangentLaplacian, KnownWeightsOfOneRightTriangle) {
  const Eigen::MatrixXd laplacian(cotangentLaplacian(triangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0})));
  // cot(90) = 0 opposite edge 1-2, cot(45) = 1 opposite edges 0-1 and 0-2.
  EXPECT_NEAR(laplacian(1, 2), 0.0, 1e-15);
  EXPECT_NEAR(laplacian(0, 1), -0.5, 1e-15);
  EXPECT_NEAR(laplacian(0, 2), -0.5, 1e-15);
  EXPECT_NEAR(laplacian(0, 0), 1.0, 1e-15);
}

TEST(MassMatrix, EveryTypeSumsToTheAreaAndFullHasKnownEntries) {
  const TriangleMesh mesh = test::icosphere(2);
  const double area = surfaceArea(mesh);
  EXPECT_NEAR(area, 4 * M_PI, 0.05 * 4 * M_PI);
  for (MassType type : {MassType::Barycentric, MassType::Voronoi, MassType::Full}) {
    const SparseMatrix mass = massMatrix(mesh, type);
    EXPECT_NEAR(mass.sum(), area, 1e-12) << static_cast<int>(type);
    EXPECT_GT(smallestEigenvalue(mass), 0.0);
  }
  TriangleMesh triangle;
  triangle.vertices.resize(3, 3);
  triangle.vertices << 0, 0, 0, 2, 0, 0, 0, 3, 0;  // area 3
  triangle.faces.resize(1, 3);
  triangle.faces << 0, 1, 2;
  const Eigen::MatrixXd full(massMatrix(triangle, MassType::Full));
  EXPECT_NEAR(full(0, 0), 0.5, 1e-15);
  EXPECT_NEAR(full(0, 1), 0.25, 1e-15);
  // Right triangle: obtuse rule does not apply; the right-angle corner gets the Voronoi
  // area (|a-c|^2 cot b + |a-b|^2 cot c)/8 = (9 * 2/3 + 4 * 3/2)/8 = 1.5.
  const Eigen::MatrixXd voronoi(massMatrix(triangle, MassType::Voronoi));
  EXPECT_NEAR(voronoi(0, 0), 1.5, 1e-14);
}

TEST(CotangentLaplacian, DegenerateFacesAreSkippedAndCounted) {
  TriangleMesh mesh = test::rectangle(1.0, 1.0, 3, 3);
  const SparseMatrix clean = cotangentLaplacian(mesh);
  // Append a zero-area face (collinear corners along the bottom edge) and a repeated corner.
  mesh.faces.conservativeResize(mesh.numFaces() + 2, 3);
  mesh.faces.row(mesh.numFaces() - 2) << 0, 1, 2;
  mesh.faces.row(mesh.numFaces() - 1) << 5, 5, 6;
  LaplacianSummary summary;
  const SparseMatrix laplacian = cotangentLaplacian(mesh, {}, &summary);
  EXPECT_EQ(summary.skipped_faces, 2);
  EXPECT_LT((Eigen::MatrixXd(laplacian) - Eigen::MatrixXd(clean)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(massMatrix(mesh).sum(), 1.0, 1e-14);
  EXPECT_TRUE(Eigen::MatrixXd(laplacian).allFinite());
}

TEST(CotangentLaplacian, NeedlesAndNonManifoldEdgesStayPositiveSemiDefinite) {
  // Three triangles on edge 0-1 (non-manifold), one of them a needle of aspect 1e5.
  TriangleMesh mesh;
  mesh.vertices.resize(5, 3);
  mesh.vertices << 0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, 0, 1, 0.5, -1e-5, 0;
  mesh.faces.resize(3, 3);
  mesh.faces << 0, 1, 2, 1, 0, 3, 1, 0, 4;
  LaplacianSummary summary;
  const SparseMatrix laplacian = cotangentLaplacian(mesh, {}, &summary);
  EXPECT_EQ(summary.skipped_faces, 0);
  const Eigen::MatrixXd dense(laplacian);
  EXPECT_LT((dense - dense.transpose()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((dense.rowwise().sum()).cwiseAbs().maxCoeff(), 1e-6);
  // PSD relative to the needle's huge weights.
  EXPECT_GT(smallestEigenvalue(laplacian), -1e-10 * dense.cwiseAbs().maxCoeff());
  // Edge 0-1 collects the three faces' cotangents, worked by hand (cot = dot / |cross|):
  // 0.75 at corner 2, 0.75 at corner 3, and h - 0.25 / h at the needle's corner 4 (h = 1e-5,
  // an angle near 180 degrees), so the edge's weight is negative: the only such edge.
  const double h = 1e-5;
  EXPECT_EQ(summary.negative_weight_edges, 1);
  const double expected_01 = -(0.75 + 0.75 + (h - 0.25 / h)) / 2;
  EXPECT_NEAR(dense(0, 1), expected_01, 1e-12 * std::abs(expected_01));
  // Edge 0-4 is opposite corner 1 of the needle, cot = 0.5 / h; edges 0-2 and 0-3 are
  // opposite corner 1 of their faces, cot = 0.5.
  EXPECT_NEAR(dense(0, 4), -0.25 / h, 1e-12 * 0.25 / h);
  EXPECT_NEAR(dense(0, 2), -0.25, 1e-9);
  EXPECT_NEAR(dense(0, 3), -0.25, 1e-9);
  EXPECT_NEAR(dense(0, 0), -(expected_01 - 0.25 - 0.25 - 0.25 / h), 1e-12 * 0.25 / h);
}

TEST(CotangentLaplacian, KnownWeightsOfATiltedEquilateralAndAnObtuseTriangle) {
  // Equilateral, side sqrt(2), in the tilted plane x + y + z = 1: cot(60) = 1 / sqrt(3).
  const Eigen::MatrixXd equilateral(cotangentLaplacian(triangle({1, 0, 0}, {0, 1, 0}, {0, 0, 1})));
  const double w = 1 / (2 * std::sqrt(3.0));
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(equilateral(i, j), i == j ? 2 * w : -w, 1e-15) << i << "," << j;
  }
  // Obtuse (0,0) (2,0) (1,0.5): cot = -0.75 at the apex (opposite edge 0-1), 2 at the base
  // corners (opposite edges 1-2 and 0-2).
  const Eigen::MatrixXd obtuse(cotangentLaplacian(triangle({0, 0, 0}, {2, 0, 0}, {1, 0.5, 0})));
  EXPECT_NEAR(obtuse(0, 1), 0.375, 1e-15);
  EXPECT_NEAR(obtuse(1, 2), -1.0, 1e-15);
  EXPECT_NEAR(obtuse(0, 2), -1.0, 1e-15);
  EXPECT_NEAR(obtuse(2, 2), 2.0, 1e-15);
  EXPECT_NEAR(obtuse(0, 0), 0.625, 1e-15);
}

TEST(CotangentLaplacian, ClampingRemovesNegativeWeights) {
  TriangleMesh mesh;
  mesh.vertices.resize(4, 3);
  // Two obtuse triangles sharing edge 0-1 whose opposite angles sum past 180 degrees.
  mesh.vertices << 0, 0, 0, 2, 0, 0, 1, 0.1, 0, 1, -0.1, 0;
  mesh.faces.resize(2, 3);
  mesh.faces << 0, 1, 2, 1, 0, 3;
  LaplacianSummary summary;
  const Eigen::MatrixXd plain(cotangentLaplacian(mesh, {}, &summary));
  EXPECT_EQ(summary.negative_weight_edges, 1);
  // Both opposite corners have cot = -0.99 / 0.2 = -4.95: a negative weight, that is a
  // positive off-diagonal entry.
  EXPECT_NEAR(plain(0, 1), 4.95, 1e-12);
  LaplacianOptions options;
  options.clamp_negative_weights = true;
  const Eigen::MatrixXd clamped(cotangentLaplacian(mesh, options, &summary));
  EXPECT_EQ(summary.clamped_edges, 1);
  EXPECT_EQ(clamped(0, 1), 0.0);
}

TEST(CotangentLaplacian, SeveralComponentsGiveOneZeroEigenvalueEach) {
  TriangleMesh first = test::rectangle(1.0, 1.0, 2, 2);
  TriangleMesh both;
  both.vertices.resize(2 * first.numVertices(), 3);
  both.vertices << first.vertices, (first.vertices.rowwise() + Eigen::RowVector3d(3, 0, 0));
  both.faces.resize(2 * first.numFaces(), 3);
  both.faces << first.faces, (first.faces.array() + first.numVertices()).matrix();
  EXPECT_EQ(zeroEigenvalues(cotangentLaplacian(both), massMatrix(both)), 2);
}

TEST(WeldDuplicateVertices, ASplitSeamWeldsBackToTheSameLaplacian) {
  const TriangleMesh mesh = test::rectangle(1.0, 1.0, 4, 4);
  // Duplicate every vertex with x > 0.4 and re-index the faces right of x = 0.5 to the copies.
  TriangleMesh split = mesh;
  const int n = mesh.numVertices();
  split.vertices.conservativeResize(2 * n, 3);
  split.vertices.bottomRows(n) = mesh.vertices;
  for (int f = 0; f < mesh.numFaces(); ++f) {
    double centroid_x = 0;
    for (int c = 0; c < 3; ++c) centroid_x += mesh.vertices(mesh.faces(f, c), 0) / 3;
    if (centroid_x > 0.5) split.faces.row(f).array() += n;
  }
  // Unwelded: the seam is a boundary, so the two halves are separate components.
  const WeldResult welded = weldDuplicateVertices(split);
  EXPECT_EQ(welded.merged_vertices, n);
  EXPECT_EQ(welded.dropped_faces, 0);
  ASSERT_EQ(welded.mesh.numVertices(), n);
  const Eigen::MatrixXd expected(cotangentLaplacian(mesh));
  const Eigen::MatrixXd actual(cotangentLaplacian(welded.mesh));
  EXPECT_LT((expected - actual).cwiseAbs().maxCoeff(), 1e-14);
  // Unreferenced copies have no mass: the eigensolver refuses them (eigenpairs_test).
  EXPECT_EQ(Eigen::VectorXd(massMatrix(split).diagonal()).minCoeff(), 0.0);
}

TEST(CotangentLaplacian, RejectsBadFaceIndexAndNonFiniteVertex) {
  TriangleMesh mesh = test::rectangle(1.0, 1.0, 1, 1);
  mesh.faces(1, 2) = 7;
  try {
    cotangentLaplacian(mesh);
    FAIL();
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), HasSubstr("face 1 refers to vertex 7 but there are 4 vertices"));
  }
  mesh = test::rectangle(1.0, 1.0, 1, 1);
  mesh.vertices(2, 1) = std::nan("");
  EXPECT_THROW(massMatrix(mesh), Error);
}

}  // namespace
}  // namespace humanfit
