#include <humanfit/core/closest_point.h>
#include <humanfit/core/error.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "test_support/error_message.h"
#include "test_support/random_points.h"

namespace humanfit {
namespace {

using testing::errorMessage;
using ::testing::HasSubstr;
using testing::randomPoints;

// A latitude-longitude sphere of the given radius whose vertex radii are scaled by a
// random factor in [1 - noise, 1 + noise]; 2 * segments * (rings - 1) triangles.
TriangleMesh noisySphere(int rings, int segments, double radius, double noise, unsigned seed) {
  std::mt19937 generator(seed);
  std::uniform_real_distribution<double> jitter(1.0 - noise, 1.0 + noise);
  TriangleMesh mesh;
  const int num_vertices = 2 + (rings - 1) * segments;
  mesh.vertices.resize(num_vertices, 3);
  mesh.vertices.row(0) << 0.0, radius * jitter(generator), 0.0;
  mesh.vertices.row(num_vertices - 1) << 0.0, -radius * jitter(generator), 0.0;
  for (int ring = 1; ring < rings; ++ring) {
    const double polar = M_PI * ring / rings;
    for (int segment = 0; segment < segments; ++segment) {
      const double azimuth = 2.0 * M_PI * segment / segments;
      const double r = radius * jitter(generator);
      mesh.vertices.row(1 + (ring - 1) * segments + segment) << r * std::sin(polar) * std::cos(azimuth),
          r * std::cos(polar), r * std::sin(polar) * std::sin(azimuth);
    }
  }
  auto vertex = [&](int ring, int segment) { return 1 + (ring - 1) * segments + segment % segments; };
  std::vector<Eigen::Vector3i> faces;
  for (int segment = 0; segment < segments; ++segment) {
    faces.emplace_back(0, vertex(1, segment + 1), vertex(1, segment));
    faces.emplace_back(num_vertices - 1, vertex(rings - 1, segment), vertex(rings - 1, segment + 1));
    for (int ring = 1; ring + 1 < rings; ++ring) {
      faces.emplace_back(vertex(ring, segment), vertex(ring, segment + 1), vertex(ring + 1, segment));
      faces.emplace_back(vertex(ring, segment + 1), vertex(ring + 1, segment + 1), vertex(ring + 1, segment));
    }
  }
  mesh.faces.resize(static_cast<int>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f) mesh.faces.row(f) = faces[f].transpose();
  return mesh;
}

Eigen::Vector3d corner(const TriangleMesh& mesh, int face, int corner_index) {
  return mesh.vertices.row(mesh.faces(face, corner_index)).transpose();
}

// The closest point over all faces, one by one.
SurfacePoint bruteForceClosest(const TriangleMesh& mesh, const Eigen::Vector3d& query) {
  SurfacePoint best;
  best.squared_distance = std::numeric_limits<double>::infinity();
  for (int f = 0; f < mesh.numFaces(); ++f) {
    Eigen::Vector3d barycentric;
    const Eigen::Vector3d point =
        closestPointOnTriangle(query, corner(mesh, f, 0), corner(mesh, f, 1), corner(mesh, f, 2), &barycentric);
    const double squared_distance = (point - query).squaredNorm();
    if (squared_distance < best.squared_distance) best = {f, barycentric, point, squared_distance};
  }
  return best;
}

// The tree's answer equals brute force in distance and is a consistent point of its face.
void expectMatchesBruteForce(const TriangleMesh& mesh, const Eigen::Vector3d& query, const SurfacePoint& found) {
  const SurfacePoint expected = bruteForceClosest(mesh, query);
  ASSERT_GE(found.face, 0);
  ASSERT_LT(found.face, mesh.numFaces());
  EXPECT_NEAR(found.squared_distance, expected.squared_distance, 1e-12);
  EXPECT_NEAR((found.point - query).squaredNorm(), found.squared_distance, 1e-12);
  EXPECT_NEAR(found.barycentric.sum(), 1.0, 1e-12);
  const Eigen::Vector3d reconstructed = found.barycentric[0] * corner(mesh, found.face, 0) +
                                        found.barycentric[1] * corner(mesh, found.face, 1) +
                                        found.barycentric[2] * corner(mesh, found.face, 2);
  EXPECT_LT((reconstructed - found.point).norm(), 1e-12);
  // Different faces only on ties: then both faces are at the same distance.
  if (found.face != expected.face) {
    EXPECT_NEAR(found.squared_distance, expected.squared_distance, 1e-15);
  }
}

// Triangle a = origin, b = x axis, c = y axis, queries 0.5 above the plane.
struct RegionCase {
  const char* region;
  Eigen::Vector3d query;
  Eigen::Vector3d expected_point;
  Eigen::Vector3d expected_barycentric;
};

TEST(ClosestPointOnTriangle, EveryVoronoiRegionHasTheKnownAnswer) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  const std::vector<RegionCase> cases = {
      {"vertex a", {-1, -2, 0.5}, {0, 0, 0}, {1, 0, 0}},
      {"vertex b", {2, -0.5, 0.5}, {1, 0, 0}, {0, 1, 0}},
      {"vertex c", {-0.5, 3, -0.5}, {0, 1, 0}, {0, 0, 1}},
      {"edge ab", {0.25, -1, 0.5}, {0.25, 0, 0}, {0.75, 0.25, 0}},
      {"edge ac", {-2, 0.75, 0.5}, {0, 0.75, 0}, {0.25, 0, 0.75}},
      {"edge bc", {1, 0.5, -0.5}, {0.75, 0.25, 0}, {0, 0.75, 0.25}},
      {"interior", {0.25, 0.5, 0.5}, {0.25, 0.5, 0}, {0.25, 0.25, 0.5}},
      {"on the triangle", {0.1, 0.2, 0}, {0.1, 0.2, 0}, {0.7, 0.1, 0.2}},
  };
  for (const RegionCase& region : cases) {
    Eigen::Vector3d barycentric;
    const Eigen::Vector3d point = closestPointOnTriangle(region.query, a, b, c, &barycentric);
    EXPECT_LT((point - region.expected_point).norm(), 1e-15) << region.region;
    EXPECT_LT((barycentric - region.expected_barycentric).norm(), 1e-15) << region.region;
    EXPECT_EQ(closestPointOnTriangle(region.query, a, b, c), point) << region.region;
  }
}

TEST(ClosestPointOnTriangle, RandomTrianglesGiveTheOptimalPoint) {
  std::mt19937 generator(21);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  auto random = [&] { return Eigen::Vector3d(uniform(generator), uniform(generator), uniform(generator)); };
  for (int trial = 0; trial < 5000; ++trial) {
    const Eigen::Vector3d a = random(), b = random(), c = random();
    const Eigen::Vector3d p = 2.0 * random();
    Eigen::Vector3d barycentric;
    const Eigen::Vector3d q = closestPointOnTriangle(p, a, b, c, &barycentric);
    EXPECT_NEAR(barycentric.sum(), 1.0, 1e-12);
    EXPECT_GE(barycentric.minCoeff(), -1e-12);
    EXPECT_LE(barycentric.maxCoeff(), 1.0 + 1e-12);
    EXPECT_LT((barycentric[0] * a + barycentric[1] * b + barycentric[2] * c - q).norm(), 1e-12);
    // q is the projection of p onto the convex triangle iff (p - q).(x - q) <= 0 for
    // every x in it, i.e. for each corner (the condition is linear in x).
    for (const Eigen::Vector3d& x : {a, b, c}) EXPECT_LE((p - q).dot(x - q), 1e-12);
  }
}

TEST(ClosestPointOnTriangle, DegenerateTrianglesActAsSegments) {
  Eigen::Vector3d barycentric;
  // Collinear corners, c between a and b.
  const Eigen::Vector3d a(0, 0, 0), b(2, 0, 0), c(1, 0, 0);
  Eigen::Vector3d q = closestPointOnTriangle(Eigen::Vector3d(1.5, 1, 0), a, b, c, &barycentric);
  EXPECT_LT((q - Eigen::Vector3d(1.5, 0, 0)).norm(), 1e-15);
  EXPECT_NEAR(barycentric.sum(), 1.0, 1e-15);
  EXPECT_LT((barycentric[0] * a + barycentric[1] * b + barycentric[2] * c - q).norm(), 1e-15);
  q = closestPointOnTriangle(Eigen::Vector3d(-1, 1, 0), a, b, c, &barycentric);
  EXPECT_EQ(q, a);
  EXPECT_EQ(barycentric, Eigen::Vector3d(1, 0, 0));
  // Two equal corners.
  q = closestPointOnTriangle(Eigen::Vector3d(0.5, -3, 1), a, a, b, &barycentric);
  EXPECT_LT((q - Eigen::Vector3d(0.5, 0, 0)).norm(), 1e-15);
  EXPECT_LT((barycentric[0] * a + barycentric[1] * a + barycentric[2] * b - q).norm(), 1e-15);
  // All corners equal.
  const Eigen::Vector3d point(1, 2, 3);
  q = closestPointOnTriangle(Eigen::Vector3d(4, 5, 6), point, point, point, &barycentric);
  EXPECT_EQ(q, point);
  EXPECT_NEAR(barycentric.sum(), 1.0, 1e-15);
  EXPECT_TRUE(barycentric.allFinite());
}

TEST(MeshClosestPoint, MatchesBruteForceOnANoisySphere) {
  const TriangleMesh mesh = noisySphere(40, 48, 0.5, 0.05, 31);
  ASSERT_EQ(mesh.numFaces(), 2 * 48 * 39);
  const MeshClosestPoint closest(mesh);
  EXPECT_EQ(closest.numFaces(), mesh.numFaces());
  EXPECT_EQ(closest.numVertices(), mesh.numVertices());
  // Queries inside, near and far outside the sphere, plus the vertices themselves.
  Points queries(2000 + 50, 3);
  queries.topRows(2000) = randomPoints(2000, 32, 1.0);
  queries.bottomRows(50) = mesh.vertices.topRows(50);
  std::vector<SurfacePoint> found;
  closest.closestAll(queries, found);
  ASSERT_EQ(found.size(), static_cast<size_t>(queries.rows()));
  for (int q = 0; q < queries.rows(); ++q) {
    const Eigen::Vector3d query = queries.row(q).transpose();
    expectMatchesBruteForce(mesh, query, found[q]);
    const SurfacePoint single = closest.closest(query);
    EXPECT_EQ(single.face, found[q].face);
    EXPECT_EQ(single.point, found[q].point);
  }
  for (int q = 2000; q < queries.rows(); ++q) EXPECT_EQ(found[q].squared_distance, 0.0);
}

TEST(MeshClosestPoint, FollowsMovedVertices) {
  TriangleMesh mesh = noisySphere(20, 24, 0.5, 0.05, 41);
  MeshClosestPoint closest(mesh);
  const Points queries = randomPoints(500, 42, 1.5);
  std::vector<SurfacePoint> found;

  // A small motion (refitted boxes).
  const Points offsets = randomPoints(mesh.numVertices(), 43, 0.01);
  mesh.vertices += offsets;
  closest.update(mesh.vertices);
  closest.closestAll(queries, found);
  for (int q = 0; q < queries.rows(); ++q) expectMatchesBruteForce(mesh, queries.row(q).transpose(), found[q]);

  // A large motion: stretch, twist and translate (boxes loosen; the tree rebuilds).
  for (int v = 0; v < mesh.numVertices(); ++v) {
    const Eigen::Vector3d p = mesh.vertices.row(v).transpose();
    const double angle = 4.0 * p.y();
    mesh.vertices.row(v) << 3.0 * (std::cos(angle) * p.x() - std::sin(angle) * p.z()) + 0.3, p.y() - 0.2,
        std::sin(angle) * p.x() + std::cos(angle) * p.z();
  }
  closest.update(mesh.vertices);
  closest.closestAll(queries, found);
  for (int q = 0; q < queries.rows(); ++q) expectMatchesBruteForce(mesh, queries.row(q).transpose(), found[q]);
}

TEST(MeshClosestPoint, HandlesTinyAndDegenerateMeshes) {
  TriangleMesh mesh;
  mesh.vertices.resize(5, 3);
  mesh.vertices << 0, 0, 0,  //
      1, 0, 0,               //
      0, 1, 0,               //
      2, 0, 0,               //
      5, 5, 5;               // unused vertex
  mesh.faces.resize(2, 3);
  mesh.faces << 0, 1, 2,  //
      0, 3, 1;            // collinear
  const MeshClosestPoint closest(mesh);
  const SurfacePoint interior = closest.closest(Eigen::Vector3d(0.25, 0.25, 1));
  EXPECT_EQ(interior.face, 0);
  EXPECT_LT((interior.point - Eigen::Vector3d(0.25, 0.25, 0)).norm(), 1e-15);
  EXPECT_NEAR(interior.squared_distance, 1.0, 1e-15);
  const SurfacePoint on_segment = closest.closest(Eigen::Vector3d(1.5, -1, 0));
  EXPECT_EQ(on_segment.face, 1);
  EXPECT_LT((on_segment.point - Eigen::Vector3d(1.5, 0, 0)).norm(), 1e-15);
  EXPECT_LT((on_segment.barycentric[0] * corner(mesh, 1, 0) + on_segment.barycentric[1] * corner(mesh, 1, 1) +
             on_segment.barycentric[2] * corner(mesh, 1, 2) - on_segment.point)
                .norm(),
            1e-15);
}

TEST(MeshClosestPoint, ReportsInvalidInput) {
  EXPECT_THAT(errorMessage([] { MeshClosestPoint closest{TriangleMesh()}; }),
              HasSubstr("the mesh is empty (0 vertices, 0 faces)"));
  TriangleMesh mesh;
  mesh.vertices = randomPoints(7, 51, 1.0);
  mesh.faces.resize(2, 3);
  mesh.faces << 0, 1, 2,  //
      3, 4, 7;
  EXPECT_THAT(errorMessage([&] { MeshClosestPoint closest(mesh); }),
              HasSubstr("face 1 refers to vertex 7 but there are 7 vertices"));
  mesh.faces(1, 2) = -1;
  EXPECT_THAT(errorMessage([&] { MeshClosestPoint closest(mesh); }), HasSubstr("refers to vertex -1"));
  mesh.faces(1, 2) = 6;
  mesh.vertices(5, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(errorMessage([&] { MeshClosestPoint closest(mesh); }),
              HasSubstr("vertex 5 has a non-finite coordinate ("));
  mesh.vertices(5, 2) = 0.0;

  MeshClosestPoint closest(mesh);
  EXPECT_THAT(errorMessage([&] { closest.update(randomPoints(6, 52, 1.0)); }),
              HasSubstr("expected 7 vertex positions (the mesh's vertex count), got 6"));
  Points moved = mesh.vertices;
  moved(2, 0) = std::numeric_limits<double>::infinity();
  EXPECT_THAT(errorMessage([&] { closest.update(moved); }), HasSubstr("vertex 2 has a non-finite coordinate (inf"));
  EXPECT_THAT(errorMessage([&] { closest.closest(Eigen::Vector3d(0, std::nan(""), 0)); }),
              HasSubstr("query point (0, nan, 0) is not finite"));
  Points queries = randomPoints(4, 53, 1.0);
  queries(3, 1) = std::numeric_limits<double>::infinity();
  std::vector<SurfacePoint> out;
  EXPECT_THAT(errorMessage([&] { closest.closestAll(queries, out); }), HasSubstr("query 3 ("));
}

}  // namespace
}  // namespace humanfit
