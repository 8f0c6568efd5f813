// Distances to a shape: exact to a mesh's surface; to a cloud, the nearest point's tangent
// plane within the plane radius (so a point on the surface between samples is at 0), or
// the distance along the query's own normal when the cloud has none, and the nearest point
// beyond the radius or without any normals.
#include "humanfit/core/shape_distance.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "test_support/error_message.h"
#include "test_support/unit_square.h"

namespace humanfit {
namespace {

// The unit square in the z = 0 plane as a 3 x 3 grid of points.
TriangleMesh grid(bool with_normals) {
  TriangleMesh cloud;
  cloud.vertices.resize(9, 3);
  for (int i = 0; i < 9; ++i) cloud.vertices.row(i) << 0.5 * (i % 3), 0.5 * (i / 3), 0.0;
  if (with_normals) cloud.normals = Points::Zero(9, 3).rowwise() + Eigen::RowVector3d(0, 0, 1);
  return cloud;
}

TEST(ShapeDistance, ToAMeshIsToItsSurface) {
  Points queries(3, 3);
  queries << 0.3, 0.6, 0.2,  // above the square
      2.0, 0.5, 0.0,         // beside it, 1 from the edge x = 1
      0.5, 0.5, -0.4;
  const Eigen::VectorXd distances = distancesToShape(queries, testing::unitSquare());
  EXPECT_NEAR(distances[0], 0.2, 1e-12);
  EXPECT_NEAR(distances[1], 1.0, 1e-12);
  EXPECT_NEAR(distances[2], 0.4, 1e-12);
}

TEST(ShapeDistance, ToACloudUsesTheTangentPlaneNearItsPoints) {
  Points queries(3, 3);
  queries << 0.25, 0.25, 0.01,  // between samples, 1 cm above the plane
      0.25, 0.25, 0.0,          // on the plane between samples
      3.0, 0.0, 0.0;            // far away: 2 from the point (1, 0, 0)
  ShapeDistanceOptions options;
  options.plane_radius = 0.5;
  const Eigen::VectorXd planes = distancesToShape(queries, grid(true), options);
  EXPECT_NEAR(planes[0], 0.01, 1e-12);
  EXPECT_NEAR(planes[1], 0.0, 1e-12);
  EXPECT_NEAR(planes[2], 2.0, 1e-12);
  // Without normals, or with the planes turned off, the nearest point counts.
  const Eigen::VectorXd points = distancesToShape(queries, grid(false), options);
  EXPECT_NEAR(points[1], std::sqrt(0.125), 1e-12);
  // A cloud without normals measured along the query points' own normals: a surface's
  // distance to the cloud along its normal.
  const Points up = Points::Zero(3, 3).rowwise() + Eigen::RowVector3d(0, 0, 1);
  const Eigen::VectorXd along = distancesToShape(queries, grid(false), options, up);
  EXPECT_NEAR(along[0], 0.01, 1e-12);
  EXPECT_NEAR(along[1], 0.0, 1e-12);
  EXPECT_NEAR(along[2], 2.0, 1e-12);
  options.plane_radius = 0.0;
  EXPECT_NEAR(distancesToShape(queries, grid(true), options)[1], std::sqrt(0.125), 1e-12);
  EXPECT_NEAR(distancesToShape(queries, grid(false), options, up)[1], std::sqrt(0.125), 1e-12);
}

TEST(ShapeDistance, RefusesAnEmptyShapeAndMismatchedNormals) {
  EXPECT_THAT(testing::errorMessage([] { distancesToShape(Points::Zero(1, 3), TriangleMesh()); }),
              ::testing::HasSubstr("the shape has no vertices"));
  EXPECT_THAT(testing::errorMessage([] { distancesToShape(Points::Zero(2, 3), grid(false), {}, Points::Zero(1, 3)); }),
              ::testing::HasSubstr("1 normals for 2 points"));
}

}  // namespace
}  // namespace humanfit
