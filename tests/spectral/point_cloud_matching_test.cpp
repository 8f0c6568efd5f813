// Spectral matching of the default body model's template (a mesh) to a point cloud of the
// same body in another pose and shape: uniform random samples of the posed surface, no faces,
// no normals (the point-cloud Laplacian estimates tangent planes by PCA). Landmarks and
// options as in body_matching_test.cpp. Ground truth: template vertex i belongs at posed
// vertex i; a mapped cloud point is scored by the posed-mesh vertex nearest to it, so the
// error is the edge-graph geodesic on the posed mesh, normalised by sqrt(its area). Also
// scored on the cloud alone (mapGeodesicError on the point-cloud shape).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <numeric>
#include <random>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/core/error.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/spectral/map_quality.h"
#include "humanfit/spectral/shape_matching.h"
#include "spectral/body_pair.h"
#include "test_support/default_model_test.h"

namespace humanfit {
namespace {

const BodyModel& model() { return testing::defaultBodyModel(); }
using testing::otherPoseAndShape;
using testing::templateLandmarks;

// `count` points uniform on the mesh surface (faces by area, uniform barycentrics), seeded.
// rest_points receives each sample's point on the rest template (same face and barycentrics).
PointCloud sampleSurface(const TriangleMesh& mesh, int count, unsigned seed, Points& rest_points) {
  std::vector<double> cumulative(mesh.numFaces());
  double total = 0;
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0)).transpose(),
                          b = mesh.vertices.row(mesh.faces(f, 1)).transpose(),
                          c = mesh.vertices.row(mesh.faces(f, 2)).transpose();
    total += 0.5 * (b - a).cross(c - a).norm();
    cumulative[f] = total;
  }
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> uniform(0, 1);
  PointCloud cloud;
  cloud.points.resize(count, 3);
  rest_points.resize(count, 3);
  const Points& rest = model().template_vertices;
  for (int i = 0; i < count; ++i) {
    const int f = static_cast<int>(std::lower_bound(cumulative.begin(), cumulative.end(), total * uniform(random)) -
                                   cumulative.begin());
    double r1 = uniform(random), r2 = uniform(random);
    if (r1 + r2 > 1) {
      r1 = 1 - r1;
      r2 = 1 - r2;
    }
    const double w[3] = {1 - r1 - r2, r1, r2};
    cloud.points.row(i).setZero();
    rest_points.row(i).setZero();
    for (int c = 0; c < 3; ++c) {
      cloud.points.row(i) += w[c] * mesh.vertices.row(mesh.faces(f, c));
      rest_points.row(i) += w[c] * rest.row(mesh.faces(f, c));
    }
  }
  return cloud;
}

using PointCloudMatching = testing::DefaultModelTest;

TEST_F(PointCloudMatching, TemplateToPosedBodyPointCloud) {
  const TriangleMesh source_mesh = templateMesh(model());
  const TriangleMesh posed = posedMesh(model(), otherPoseAndShape());
  Points rest_points;
  const PointCloud cloud = sampleSurface(posed, 3000, 17, rest_points);
  // Landmarks: the cloud point whose rest-pose point is nearest each template landmark.
  const KdTree rest_tree(rest_points);
  std::vector<std::pair<int, int>> landmarks;
  for (int l : templateLandmarks()) {
    landmarks.emplace_back(l, rest_tree.nearest(model().template_vertices.row(l).transpose()));
  }
  SpectralShape source(source_mesh);
  SpectralShape target = SpectralShape::fromPointCloud(cloud);
  MatchOptions options;
  options.descriptor_basis_size = 50;
  options.initial_size = 20;
  options.final_size = 50;
  options.zoomout_step = 5;
  options.functional_map.orientation_weight = 0;  // the cloud has no normals
  const MatchResult result = matchShapes(source, target, landmarks, options);
  ASSERT_EQ(result.point_map.size(), source_mesh.numVertices());
  // Score on the posed mesh: each mapped cloud point stands for its nearest posed vertex.
  const KdTree posed_tree(posed);
  const Eigen::VectorXi nearest_vertex = posed_tree.nearestIndices(cloud.points);
  Eigen::VectorXi mapped(result.point_map.size()), identity(result.point_map.size());
  for (int i = 0; i < mapped.size(); ++i) mapped[i] = nearest_vertex[result.point_map[i]];
  std::iota(identity.data(), identity.data() + identity.size(), 0);
  const MapQuality quality = mapGeodesicError(posed, mapped, identity);
  // The floor of this scoring: mapping every template vertex to the cloud point nearest its
  // true posed position.
  const Eigen::VectorXi best_points = KdTree(cloud.points).nearestIndices(posed.vertices);
  Eigen::VectorXi best(identity.size());
  for (int i = 0; i < best.size(); ++i) best[i] = nearest_vertex[best_points[i]];
  const MapQuality floor = mapGeodesicError(posed, best, identity);
  // Scored on the cloud itself (edges of its local triangles), ground truth the cloud point
  // whose rest-pose point is nearest each template vertex (as the landmarks).
  const Eigen::VectorXi cloud_truth = rest_tree.nearestIndices(model().template_vertices);
  const MapQuality on_cloud = mapGeodesicError(target, result.point_map, cloud_truth);
  // Left/right: lateral template vertices (|x| > 5 cm) mapped to a point on the same side at rest.
  int lateral = 0, same = 0;
  for (int i = 0; i < source_mesh.numVertices(); ++i) {
    const double x = model().template_vertices(i, 0);
    if (std::abs(x) < 0.05) continue;
    ++lateral;
    if ((x > 0) == (rest_points(result.point_map[i], 0) > 0)) ++same;
  }
  const double same_side = static_cast<double>(same) / lateral;
  std::printf(
      "point cloud (3000 points, %d local triangles): ZoomOut 20->50 %s\n  scoring floor %s\n"
      "  on the cloud's local triangles %s\n  same side %.4f; %s\n",
      target.pointCloudOperators().summary.local_triangles, quality.oneLine().c_str(), floor.oneLine().c_str(),
      on_cloud.oneLine().c_str(), same_side, result.oneLine().c_str());
  EXPECT_LT(quality.mean_error, 0.07);
  EXPECT_LT(on_cloud.mean_error, 0.07);
  EXPECT_GT(same_side, 0.97);
}

// The orientation term needs the cloud's sides; without normals matchShapes says so before
// any eigenpairs are computed.
TEST_F(PointCloudMatching, TheOrientationTermAsksForTheCloudsNormals) {
  Points rest_points;
  const PointCloud cloud = sampleSurface(posedMesh(model(), otherPoseAndShape()), 3000, 17, rest_points);
  ASSERT_FALSE(cloud.hasNormals());
  SpectralShape source(templateMesh(model()));
  SpectralShape target = SpectralShape::fromPointCloud(cloud);
  try {
    matchShapes(source, target, {});
    FAIL() << "matchShapes accepted a cloud without normals for the orientation term";
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), ::testing::HasSubstr("outward normals"));
    EXPECT_THAT(error.what(), ::testing::HasSubstr("orientation_weight = 0"));
  }
  EXPECT_EQ(source.eigenbasisComputations(), 0);
}

}  // namespace
}  // namespace humanfit
