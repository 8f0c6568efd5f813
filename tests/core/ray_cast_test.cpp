#include <humanfit/core/error.h>
#include <humanfit/core/ray_cast.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "test_support/error_message.h"
#include "test_support/random_points.h"
#include "test_support/unit_square.h"

namespace humanfit {
namespace {

using testing::errorMessage;
using ::testing::HasSubstr;
using testing::unitSquare;

TEST(RayTriangleIntersection, HitPointAndBarycentricCoordinates) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  double t = 0.0;
  Eigen::Vector3d barycentric;
  ASSERT_TRUE(
      rayTriangleIntersection(Eigen::Vector3d(0.2, 0.3, 2.0), Eigen::Vector3d(0, 0, -2.0), a, b, c, t, barycentric));
  EXPECT_DOUBLE_EQ(t, 1.0);  // in units of the (non-unit) direction
  EXPECT_NEAR(barycentric[0], 0.5, 1e-15);
  EXPECT_NEAR(barycentric[1], 0.2, 1e-15);
  EXPECT_NEAR(barycentric[2], 0.3, 1e-15);
  // Behind the origin, outside the triangle, parallel to it, degenerate triangle.
  EXPECT_FALSE(
      rayTriangleIntersection(Eigen::Vector3d(0.2, 0.3, 2.0), Eigen::Vector3d(0, 0, 1), a, b, c, t, barycentric));
  EXPECT_FALSE(
      rayTriangleIntersection(Eigen::Vector3d(0.8, 0.3, 2.0), Eigen::Vector3d(0, 0, -1), a, b, c, t, barycentric));
  EXPECT_FALSE(
      rayTriangleIntersection(Eigen::Vector3d(0.2, 0.3, 0.0), Eigen::Vector3d(1, 0, 0), a, b, c, t, barycentric));
  EXPECT_FALSE(
      rayTriangleIntersection(Eigen::Vector3d(0.2, 0.0, 1.0), Eigen::Vector3d(0, 0, -1), a, b, b, t, barycentric));
}

TEST(MeshRayCaster, NearestHitAndMaximumDistance) {
  TriangleMesh mesh = unitSquare();
  // A second copy of the square at z = -1: the ray from above must stop at z = 0.
  mesh.vertices.conservativeResize(8, 3);
  mesh.vertices.bottomRows(4) = mesh.vertices.topRows(4);
  mesh.vertices.bottomRows(4).col(2).setConstant(-1.0);
  mesh.faces.conservativeResize(4, 3);
  mesh.faces.bottomRows(2) = mesh.faces.topRows(2).array() + 4;
  const MeshRayCaster caster(mesh);
  EXPECT_EQ(caster.numFaces(), 4);
  const RayHit hit = caster.firstHit(Eigen::Vector3d(0.75, 0.25, 3.0), Eigen::Vector3d(0, 0, -10));
  ASSERT_TRUE(hit.hit());
  EXPECT_EQ(hit.face, 0);
  EXPECT_DOUBLE_EQ(hit.distance, 3.0);  // direction normalised: metres
  EXPECT_TRUE(hit.point.isApprox(Eigen::Vector3d(0.75, 0.25, 0.0)));
  const Eigen::Vector3d corners_sum = hit.barycentric[0] * mesh.vertices.row(0) +
                                      hit.barycentric[1] * mesh.vertices.row(1) +
                                      hit.barycentric[2] * mesh.vertices.row(2);
  EXPECT_LT((corners_sum - hit.point).norm(), 1e-15);
  // From below, the lower square comes first.
  EXPECT_EQ(caster.firstHit(Eigen::Vector3d(0.25, 0.75, -3.0), Eigen::Vector3d(0, 0, 1)).face, 3);
  EXPECT_FALSE(caster.firstHit(Eigen::Vector3d(0.75, 0.25, 3.0), Eigen::Vector3d(0, 0, -1), 2.5).hit());
  EXPECT_FALSE(caster.firstHit(Eigen::Vector3d(1.5, 0.25, 3.0), Eigen::Vector3d(0, 0, -1)).hit());
  // A ray in a box face's plane (zero direction components) still finds the square.
  EXPECT_EQ(caster.firstHit(Eigen::Vector3d(0.75, 0.25, 1.0), Eigen::Vector3d(0, 0, -1)).face, 0);
}

// The hierarchy must find exactly what testing every triangle finds.
TEST(MeshRayCaster, MatchesBruteForceOnATriangleSoup) {
  const Points corners = testing::randomPoints(3 * 600, 7);
  TriangleMesh soup;
  soup.vertices.resize(corners.rows(), 3);
  soup.faces.resize(600, 3);
  std::mt19937 generator(11);
  std::uniform_real_distribution<double> small(-0.1, 0.1);
  for (int f = 0; f < 600; ++f) {
    // Small triangles around random centres.
    for (int k = 0; k < 3; ++k) {
      for (int axis = 0; axis < 3; ++axis) soup.vertices(3 * f + k, axis) = corners(3 * f, axis) + small(generator);
    }
    soup.faces.row(f) << 3 * f, 3 * f + 1, 3 * f + 2;
  }
  const MeshRayCaster caster(soup);
  const Points origins = testing::randomPoints(2000, 8, 1.5);
  const Points targets = testing::randomPoints(2000, 9, 0.5);
  const Points directions = targets - origins;
  std::vector<RayHit> hits;
  caster.firstHitAll(origins, directions, hits);
  ASSERT_EQ(hits.size(), 2000u);
  int num_hits = 0;
  for (int r = 0; r < 2000; ++r) {
    const Eigen::Vector3d origin = origins.row(r).transpose();
    const Eigen::Vector3d direction = directions.row(r).normalized().transpose();
    double best = std::numeric_limits<double>::infinity();
    for (int f = 0; f < 600; ++f) {
      double t = 0.0;
      Eigen::Vector3d barycentric;
      if (rayTriangleIntersection(origin, direction, soup.vertices.row(3 * f).transpose(),
                                  soup.vertices.row(3 * f + 1).transpose(), soup.vertices.row(3 * f + 2).transpose(), t,
                                  barycentric)) {
        best = std::min(best, t);
      }
    }
    ASSERT_EQ(hits[r].hit(), std::isfinite(best)) << "ray " << r;
    if (hits[r].hit()) {
      ++num_hits;
      EXPECT_DOUBLE_EQ(hits[r].distance, best) << "ray " << r;
    }
  }
  EXPECT_GT(num_hits, 500);  // the comparison is not vacuous
}

TEST(MeshRayCaster, ClearErrors) {
  EXPECT_THAT(errorMessage([] { MeshRayCaster caster{TriangleMesh()}; }), HasSubstr("the mesh is empty"));
  TriangleMesh bad = unitSquare();
  bad.faces(1, 2) = 9;
  EXPECT_THAT(errorMessage([&] { MeshRayCaster caster(bad); }), HasSubstr("face 1 refers to vertex 9 but there are"));
  bad = unitSquare();
  bad.vertices(2, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(errorMessage([&] { MeshRayCaster caster(bad); }), HasSubstr("vertex 2"));
  const MeshRayCaster caster(unitSquare());
  EXPECT_THAT(errorMessage([&] { caster.firstHit(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()); }),
              HasSubstr("must be finite and non-zero"));
  Points origins(2, 3), directions(2, 3);
  origins.setZero();
  directions << 0, 0, 1, 0, 0, 0;
  std::vector<RayHit> hits;
  EXPECT_THAT(errorMessage([&] { caster.firstHitAll(origins, directions, hits); }), HasSubstr("ray 1: "));
}

}  // namespace
}  // namespace humanfit
