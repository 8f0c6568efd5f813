// Heat-method geodesics (Crane et al. 2013) on meshes and point clouds against exact
// distances: great-circle arcs on the unit sphere, straight lines on a flat rectangle;
// and against the edge-path (Dijkstra) distances, which are longer.
#include "humanfit/spectral/heat_geodesics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "humanfit/spectral/geodesic_distance.h"
#include "test_meshes.h"
#include "test_support/error_message.h"

namespace humanfit {
namespace {

using testing::errorMessage;
using ::testing::HasSubstr;

// Mean of |computed - exact| / exact over vertices with exact >= min_distance.
double meanRelativeError(const Eigen::VectorXd& computed, const Eigen::VectorXd& exact, double min_distance) {
  double sum = 0;
  int count = 0;
  for (int v = 0; v < exact.size(); ++v) {
    if (exact[v] < min_distance) continue;
    sum += std::abs(computed[v] - exact[v]) / exact[v];
    ++count;
  }
  return sum / count;
}

Eigen::VectorXd greatCircleDistances(const Points& points, int source) {
  Eigen::VectorXd exact(points.rows());
  for (int v = 0; v < points.rows(); ++v) {
    exact[v] = std::acos(std::clamp(points.row(v).normalized().dot(points.row(source).normalized()), -1.0, 1.0));
  }
  return exact;
}

Eigen::VectorXd euclideanDistances(const Points& points, int source) {
  Eigen::VectorXd exact(points.rows());
  for (int v = 0; v < points.rows(); ++v) exact[v] = (points.row(v) - points.row(source)).norm();
  return exact;
}

PointCloud sphereCloud(int count, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<double> normal(0, 1);
  PointCloud cloud;
  cloud.points.resize(count, 3);
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d p(normal(random), normal(random), normal(random));
    cloud.points.row(i) = p.normalized().transpose();
  }
  return cloud;
}

int closestTo(const Points& points, const Eigen::Vector3d& target) {
  int best = 0;
  for (int v = 1; v < points.rows(); ++v) {
    if ((points.row(v).transpose() - target).norm() < (points.row(best).transpose() - target).norm()) best = v;
  }
  return best;
}

TEST(HeatGeodesics, UnitSphereMeshMatchesGreatCircles) {
  const TriangleMesh sphere = test::icosphere(5);  // 10242 vertices
  const HeatGeodesics heat(sphere);
  const int source = 0;
  const Eigen::VectorXd exact = greatCircleDistances(sphere.vertices, source);
  const Eigen::VectorXd distance = heat.distances({source});
  const Eigen::VectorXd dijkstra = dijkstraDistances(sphere, {source});
  EXPECT_EQ(distance[source], 0.0);
  const double heat_error = meanRelativeError(distance, exact, 0.1);
  const double dijkstra_error = meanRelativeError(dijkstra, exact, 0.1);
  double heat_bias = 0;
  for (int v = 0; v < exact.size(); ++v) heat_bias += distance[v] - exact[v];
  std::printf(
      "sphere mesh (10242 vertices, t = %.3g): heat mean relative error %.3g%% (mean signed %.3g), "
      "Dijkstra %.3g%%\n",
      heat.time(), 100 * heat_error, heat_bias / exact.size(), 100 * dijkstra_error);
  EXPECT_LT(heat_error, 0.03);
  EXPECT_LT(heat_error, dijkstra_error);
  // Edge paths are never shorter than the surface geodesic (up to the chord/arc difference).
  for (int v = 0; v < exact.size(); ++v) EXPECT_GE(dijkstra[v], 0.99 * exact[v]);
  // A few queries reuse the factorisation; two sources give the pointwise minimum.
  const int antipode = closestTo(sphere.vertices, -sphere.vertices.row(source).transpose());
  const Eigen::VectorXd both = heat.distances({source, antipode});
  const Eigen::VectorXd from_antipode = greatCircleDistances(sphere.vertices, antipode);
  const Eigen::VectorXd exact_both = exact.cwiseMin(from_antipode);
  EXPECT_LT(meanRelativeError(both, exact_both, 0.1), 0.03);
  EXPECT_NEAR(both[antipode], 0.0, 0.01);
}

TEST(HeatGeodesics, UnitSpherePointCloudMatchesGreatCircles) {
  const PointCloud cloud = sphereCloud(6000, 3);
  const HeatGeodesics heat(cloud, PointCloudLaplacianOptions{});
  const int source = 0;
  const Eigen::VectorXd exact = greatCircleDistances(cloud.points, source);
  const Eigen::VectorXd distance = heat.distances({source});
  const double error = meanRelativeError(distance, exact, 0.1);
  std::printf("sphere cloud (6000 points, t = %.3g): heat mean relative error %.3g%%\n", heat.time(), 100 * error);
  EXPECT_EQ(distance[source], 0.0);
  EXPECT_LT(error, 0.03);
}

TEST(HeatGeodesics, FlatRectangleMatchesEuclideanDistances) {
  const TriangleMesh mesh = test::rectangle(1.0, 0.6, 80, 48);
  const int source = closestTo(mesh.vertices, Eigen::Vector3d(0.4, 0.3, 0));
  const Eigen::VectorXd exact = euclideanDistances(mesh.vertices, source);
  const Eigen::VectorXd distance = heatGeodesicDistances(mesh, {source});
  const Eigen::VectorXd dijkstra = dijkstraDistances(mesh, {source});
  const double heat_error = meanRelativeError(distance, exact, 0.05);
  const double dijkstra_error = meanRelativeError(dijkstra, exact, 0.05);
  // A point cloud of the same rectangle.
  std::mt19937 random(4);
  std::uniform_real_distribution<double> uniform(0, 1);
  PointCloud cloud;
  cloud.points.resize(5000, 3);
  for (int i = 0; i < cloud.numPoints(); ++i) cloud.points.row(i) << uniform(random), 0.6 * uniform(random), 0.0;
  const int cloud_source = closestTo(cloud.points, Eigen::Vector3d(0.4, 0.3, 0));
  const Eigen::VectorXd cloud_distance = heatGeodesicDistances(cloud, {cloud_source});
  const double cloud_error = meanRelativeError(cloud_distance, euclideanDistances(cloud.points, cloud_source), 0.05);
  std::printf("rectangle: heat mean relative error mesh %.3g%% (Dijkstra %.3g%%), cloud (5000 points) %.3g%%\n",
              100 * heat_error, 100 * dijkstra_error, 100 * cloud_error);
  EXPECT_LT(heat_error, 0.03);
  EXPECT_LT(heat_error, dijkstra_error);
  EXPECT_LT(cloud_error, 0.03);
}

TEST(HeatGeodesics, ComponentsWithoutSourceAreInfinite) {
  TriangleMesh first = test::icosphere(2), second = test::icosphere(2);
  TriangleMesh both;
  both.vertices.resize(first.numVertices() * 2, 3);
  both.vertices << first.vertices, second.vertices.rowwise() + Eigen::RowVector3d(3, 0, 0);
  both.faces.resize(first.numFaces() * 2, 3);
  both.faces << first.faces, second.faces.array() + first.numVertices();
  const HeatGeodesics heat(both);
  const Eigen::VectorXd distance = heat.distances({0});
  for (int v = 0; v < first.numVertices(); ++v) EXPECT_TRUE(std::isfinite(distance[v])) << v;
  for (int v = first.numVertices(); v < both.numVertices(); ++v) EXPECT_TRUE(std::isinf(distance[v])) << v;
  // One source per component: both finite, each zero at its source.
  const Eigen::VectorXd two = heat.distances({0, first.numVertices() + 5});
  EXPECT_TRUE(two.allFinite());
  EXPECT_EQ(two[first.numVertices() + 5], 0.0);
}

TEST(HeatGeodesics, RefusesBadInput) {
  const TriangleMesh sphere = test::icosphere(1);
  const HeatGeodesics heat(sphere);
  EXPECT_THAT(errorMessage([&] { heat.distances({}); }), HasSubstr("no source vertex given"));
  EXPECT_THAT(errorMessage([&] {
                heat.distances({3, 42});
              }),
              HasSubstr("source 1 is vertex 42 but the shape has 42 vertices"));
  TriangleMesh unreferenced = sphere;
  unreferenced.vertices.conservativeResize(sphere.numVertices() + 1, 3);
  unreferenced.vertices.row(sphere.numVertices()) << 2, 2, 2;
  EXPECT_THAT(errorMessage([&] { HeatGeodesics bad(unreferenced); }), HasSubstr("vertex 42 is in no usable triangle"));
  HeatGeodesicOptions options;
  options.time_factor = 0;
  EXPECT_THAT(errorMessage([&] { HeatGeodesics bad(sphere, options); }), HasSubstr("time_factor must be positive"));
  TriangleMesh out_of_range = sphere;
  out_of_range.faces(7, 2) = 99;
  EXPECT_THAT(errorMessage([&] { HeatGeodesics bad(out_of_range); }),
              HasSubstr("face 7 refers to vertex 99 but there are 42 vertices"));
}

}  // namespace
}  // namespace humanfit
