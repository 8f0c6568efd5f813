// Spectral matching of the default body model's template to the same body in another pose
// and shape: same connectivity (ground truth = identity), and remeshed to another
// connectivity (ground truth = the target vertex whose rest-pose surface point is nearest).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <map>
#include <numeric>
#include <random>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/core/closest_point.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/spectral/cotangent_laplacian.h"
#include "humanfit/spectral/map_conversion.h"
#include "humanfit/spectral/zoomout.h"
#include "humanfit/spectral/map_quality.h"
#include "humanfit/spectral/shape_matching.h"
#include "spectral/body_pair.h"
#include "test_support/default_model_test.h"

namespace humanfit {
namespace {

const BodyModel& model() { return testing::defaultBodyModel(); }
using testing::otherPoseAndShape;
using testing::templateLandmarks;

// A target with the same surface and another connectivity: about a third of the edges
// flipped (where the flip keeps both triangles well shaped), every vertex moved within the
// surface by up to 0.3 mean edge lengths (projected back onto the posed surface), and the
// vertices shuffled. rest_points receives each new vertex's rest-pose surface point.
TriangleMesh remeshed(const TriangleMesh& posed, Points& rest_points) {
  std::mt19937 random(7);
  TriangleMesh mesh = posed;
  std::map<std::pair<int, int>, std::vector<int>> edge_faces;
  for (int f = 0; f < mesh.numFaces(); ++f) {
    for (int c = 0; c < 3; ++c) {
      const int a = mesh.faces(f, c), b = mesh.faces(f, (c + 1) % 3);
      edge_faces[{std::min(a, b), std::max(a, b)}].push_back(f);
    }
  }
  std::vector<bool> used(mesh.numFaces(), false);
  std::uniform_real_distribution<double> uniform(0, 1);
  auto position = [&](int v) { return Eigen::Vector3d(mesh.vertices.row(v).transpose()); };
  for (const auto& edge_and_faces : edge_faces) {
    const std::pair<int, int>& edge = edge_and_faces.first;  // (lambdas capture no structured bindings before C++20)
    const std::vector<int>& faces = edge_and_faces.second;
    if (faces.size() != 2 || used[faces[0]] || used[faces[1]] || uniform(random) > 0.5) continue;
    auto opposite = [&](int f) {
      for (int c = 0; c < 3; ++c) {
        if (mesh.faces(f, c) != edge.first && mesh.faces(f, c) != edge.second) return mesh.faces(f, c);
      }
      return -1;
    };
    const int p = opposite(faces[0]), q = opposite(faces[1]);
    if (edge_faces.count({std::min(p, q), std::max(p, q)})) continue;
    // Keep the orientation of face 0: it runs a -> b -> p for its edge (a, b).
    int a = edge.first, b = edge.second;
    for (int c = 0; c < 3; ++c) {
      if (mesh.faces(faces[0], c) == edge.second && mesh.faces(faces[0], (c + 1) % 3) == edge.first) std::swap(a, b);
    }
    const Eigen::Vector3i first(a, q, p), second(q, b, p);
    if (triangleQuality(position(a), position(q), position(p)) < 0.4 ||
        triangleQuality(position(q), position(b), position(p)) < 0.4)
      continue;
    mesh.faces.row(faces[0]) = first.transpose();
    mesh.faces.row(faces[1]) = second.transpose();
    used[faces[0]] = used[faces[1]] = true;
  }
  double edge_length = 0;
  for (int f = 0; f < posed.numFaces(); ++f)
    edge_length += (position(posed.faces(f, 0)) - position(posed.faces(f, 1))).norm();
  edge_length /= posed.numFaces();
  const MeshClosestPoint surface(posed);
  std::normal_distribution<double> normal(0, 0.15 * edge_length);
  const Points& rest = model().template_vertices;
  Points moved(mesh.numVertices(), 3);
  Points moved_rest(mesh.numVertices(), 3);
  for (int v = 0; v < mesh.numVertices(); ++v) {
    const Eigen::Vector3d offset(normal(random), normal(random), normal(random));
    const SurfacePoint point = surface.closest(position(v) + offset);
    moved.row(v) = point.point.transpose();
    moved_rest.row(v).setZero();
    for (int c = 0; c < 3; ++c) moved_rest.row(v) += point.barycentric[c] * rest.row(posed.faces(point.face, c));
  }
  std::vector<int> order(mesh.numVertices());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), random);  // new vertex k is old vertex order[k]
  std::vector<int> new_index(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) new_index[order[k]] = static_cast<int>(k);
  TriangleMesh result;
  result.vertices.resize(mesh.numVertices(), 3);
  rest_points.resize(mesh.numVertices(), 3);
  for (std::size_t k = 0; k < order.size(); ++k) {
    result.vertices.row(k) = moved.row(order[k]);
    rest_points.row(k) = moved_rest.row(order[k]);
  }
  result.faces = mesh.faces;
  for (int f = 0; f < result.numFaces(); ++f) {
    for (int c = 0; c < 3; ++c) result.faces(f, c) = new_index[mesh.faces(f, c)];
  }
  return result;
}

// Fraction of clearly lateral source vertices (|x| > 5 cm at rest) whose mapped target
// vertex lies on the same side at rest (a left/right swap gives ~0).
double sameSideFraction(const Eigen::VectorXi& point_map, const Points& target_rest_points) {
  const Points& rest = model().template_vertices;
  int lateral = 0, same = 0;
  for (int i = 0; i < rest.rows(); ++i) {
    if (std::abs(rest(i, 0)) < 0.05) continue;
    ++lateral;
    if ((rest(i, 0) > 0) == (target_rest_points(point_map[i], 0) > 0)) ++same;
  }
  return static_cast<double>(same) / lateral;
}

MatchOptions testOptions() {
  MatchOptions options;
  options.descriptor_basis_size = 50;
  options.initial_size = 20;
  options.final_size = 50;
  options.zoomout_step = 5;  // 6 iterations instead of 30: the exact k-d tree search dominates
  return options;
}

using BodyMatching = testing::DefaultModelTest;

TEST_F(BodyMatching, SameConnectivityOtherPoseAndShape) {
  const TriangleMesh source_mesh = templateMesh(model());
  const TriangleMesh target_mesh = posedMesh(model(), otherPoseAndShape());
  SpectralShape source(source_mesh), target(target_mesh);
  std::vector<std::pair<int, int>> landmarks;
  for (int l : templateLandmarks()) landmarks.emplace_back(l, l);
  const MatchResult result = matchShapes(source, target, landmarks, testOptions());
  Eigen::VectorXi identity(source_mesh.numVertices());
  std::iota(identity.data(), identity.data() + identity.size(), 0);
  const MapQuality quality = mapGeodesicError(target_mesh, result.point_map, identity);
  const MapQuality initial =
      mapGeodesicError(target_mesh,
                       pointMapFromFunctionalMap(result.initial_functional_map, source.eigenbasis(50).eigenvectors,
                                                 target.eigenbasis(50).eigenvectors),
                       identity);
  const double same_side = sameSideFraction(result.point_map, model().template_vertices);
  std::printf("same connectivity: initial k=20 %s\n  ZoomOut 20->50 %s\n  same side %.4f; %s\n",
              initial.oneLine().c_str(), quality.oneLine().c_str(), same_side, result.oneLine().c_str());
  EXPECT_LT(quality.mean_error, 0.03);
  EXPECT_LT(quality.mean_error, initial.mean_error);
  EXPECT_GT(same_side, 0.97);
}

// ZoomOut iterated on 3000 of the template's 13380 vertices, then one full point map: as
// accurate as iterating on every vertex (ZoomOutOptions::sample_vertices; the registration
// iterates on every vertex).
TEST_F(BodyMatching, ZoomOutOnSampledVerticesMapsAsWellAsOnAll) {
  const TriangleMesh source_mesh = templateMesh(model());
  const TriangleMesh target_mesh = posedMesh(model(), otherPoseAndShape());
  SpectralShape source(source_mesh), target(target_mesh);
  std::vector<std::pair<int, int>> landmarks;
  for (int l : templateLandmarks()) landmarks.emplace_back(l, l);
  const MatchOptions options = testOptions();
  const MatchResult full = matchShapes(source, target, landmarks, options);
  ZoomOutOptions sampled_options;
  sampled_options.final_size = options.final_size;
  sampled_options.step = options.zoomout_step;
  sampled_options.sample_vertices = 3000;
  const ZoomOutResult sampled = zoomOut(full.initial_functional_map, source.eigenbasis(50), source.mass(),
                                        target.eigenbasis(50), sampled_options);
  ASSERT_EQ(sampled.point_map.size(), source_mesh.numVertices());
  Eigen::VectorXi identity(source_mesh.numVertices());
  std::iota(identity.data(), identity.data() + identity.size(), 0);
  const MapQuality full_quality = mapGeodesicError(target_mesh, full.point_map, identity);
  const MapQuality sampled_quality = mapGeodesicError(target_mesh, sampled.point_map, identity);
  std::printf("ZoomOut on every vertex: %s (%.2f s)\n  on 3000: %s (%.2f s)\n", full_quality.oneLine().c_str(),
              full.zoomout.seconds, sampled_quality.oneLine().c_str(), sampled.seconds);
  EXPECT_LT(sampled_quality.mean_error, 0.03);
  EXPECT_LT(sampled_quality.mean_error, 1.2 * full_quality.mean_error);
}

// The other pose and shape, remeshed; ground truth: the target vertex whose rest-pose point
// is nearest each template vertex.
struct RemeshedTarget {
  Points rest_points;
  TriangleMesh mesh = remeshed(posedMesh(model(), otherPoseAndShape()), rest_points);
  Eigen::VectorXi ground_truth = KdTree(rest_points).nearestIndices(model().template_vertices);
};

TEST_F(BodyMatching, RemeshedTargetOtherPoseAndShape) {
  const RemeshedTarget pair;
  SpectralShape source(templateMesh(model())), target(pair.mesh);
  std::vector<std::pair<int, int>> landmarks;
  for (int l : templateLandmarks()) landmarks.emplace_back(l, pair.ground_truth[l]);
  const MatchResult result = matchShapes(source, target, landmarks, testOptions());
  const MapQuality quality = mapGeodesicError(pair.mesh, result.point_map, pair.ground_truth);
  const double same_side = sameSideFraction(result.point_map, pair.rest_points);
  std::printf("remeshed: ZoomOut 20->50 %s\n  same side %.4f; %s\n", quality.oneLine().c_str(), same_side,
              result.oneLine().c_str());
  EXPECT_LT(quality.mean_error, 0.05);
  EXPECT_GT(same_side, 0.97);
}

// Without landmarks the descriptors are left-right symmetric, so they cannot tell the map
// from its mirror image; the orientation term (orientation_operator.h) can.
TEST_F(BodyMatching, TheOrientationTermKeepsTheSidesWithoutLandmarks) {
  const RemeshedTarget pair;
  SpectralShape source(templateMesh(model())), target(pair.mesh);
  MatchOptions without = testOptions();
  without.functional_map.orientation_weight = 0;
  const MatchResult unoriented = matchShapes(source, target, {}, without);
  const MatchResult oriented = matchShapes(source, target, {}, testOptions());
  const MapQuality unoriented_quality = mapGeodesicError(pair.mesh, unoriented.point_map, pair.ground_truth);
  const MapQuality quality = mapGeodesicError(pair.mesh, oriented.point_map, pair.ground_truth);
  const double unoriented_side = sameSideFraction(unoriented.point_map, pair.rest_points);
  const double same_side = sameSideFraction(oriented.point_map, pair.rest_points);
  std::printf("no landmarks, orientation weight 0: %s, same side %.4f\n  orientation weight %g: %s, same side %.4f\n",
              unoriented_quality.oneLine().c_str(), unoriented_side, testOptions().functional_map.orientation_weight,
              quality.oneLine().c_str(), same_side);
  // Measured: 0.147 and 0.891 without the term, 0.030 and 1.000 with it.
  EXPECT_LT(quality.mean_error, 0.05);
  EXPECT_GT(same_side, 0.99);
  EXPECT_LT(quality.mean_error, 0.5 * unoriented_quality.mean_error);
}

}  // namespace
}  // namespace humanfit
