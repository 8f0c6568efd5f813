#include "humanfit/spectral/heat_geodesics.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "humanfit/core/error.h"
#include "humanfit/core/mesh_checks.h"

namespace humanfit {
namespace {

int findRoot(std::vector<int>& parent, int v) {
  while (parent[v] != v) {
    parent[v] = parent[parent[v]];
    v = parent[v];
  }
  return v;
}

HeatGeodesicOptions withQuality(HeatGeodesicOptions options, double minimum_face_quality) {
  options.minimum_face_quality = minimum_face_quality;
  return options;
}

}  // namespace

HeatGeodesics::HeatGeodesics(const TriangleMesh& mesh, const HeatGeodesicOptions& options)
    : HeatGeodesics(mesh.vertices, mesh.faces, Eigen::VectorXd::Ones(mesh.numFaces()), options) {}

HeatGeodesics::HeatGeodesics(const PointCloud& cloud, const PointCloudLaplacianOptions& laplacian_options,
                             const HeatGeodesicOptions& options)
    : HeatGeodesics(cloud.points, pointCloudLaplacian(cloud, laplacian_options),
                    withQuality(options, laplacian_options.minimum_face_quality)) {}

HeatGeodesics::HeatGeodesics(const Points& points, const PointCloudOperators& operators,
                             const HeatGeodesicOptions& options)
    : HeatGeodesics(points, operators.triangles, operators.triangle_weights, options) {}

HeatGeodesics::HeatGeodesics(const Points& vertices, const Triangles& triangles, const Eigen::VectorXd& weights,
                             const HeatGeodesicOptions& options)
    : vertices_(vertices) {
  validateHeatGeodesicOptions(options);
  const int n = static_cast<int>(vertices.rows());
  if (n == 0) throw Error("HeatGeodesics: the shape has no vertices");
  if (weights.size() != triangles.rows()) {
    throw Error("HeatGeodesics: " + std::to_string(triangles.rows()) + " triangles but " +
                std::to_string(weights.size()) + " weights");
  }
  requireFiniteRows(vertices, "HeatGeodesics: ");
  requireFaceIndicesInRange(triangles, n, "HeatGeodesics: ");
  // Keep the well-shaped triangles; precompute grad psi_c = N x e_c / (2 A) per corner.
  std::vector<int> kept;
  double edge_sum = 0;
  for (int t = 0; t < triangles.rows(); ++t) {
    if (!(weights[t] > 0)) throw Error("HeatGeodesics: triangle " + std::to_string(t) + " has a weight <= 0");
    const Eigen::Vector3d a = vertices.row(triangles(t, 0)).transpose(), b = vertices.row(triangles(t, 1)).transpose(),
                          c = vertices.row(triangles(t, 2)).transpose();
    if (triangleQuality(a, b, c) < options.minimum_face_quality) continue;
    kept.push_back(t);
    edge_sum += (b - a).norm() + (c - b).norm() + (a - c).norm();
  }
  if (kept.empty()) throw Error("HeatGeodesics: the shape has no usable triangle");
  const int num_kept = static_cast<int>(kept.size());
  triangles_.resize(num_kept, 3);
  weights_.resize(num_kept);
  corner_gradients_.resize(num_kept, 9);
  weighted_areas_.resize(num_kept);
  for (int k = 0; k < num_kept; ++k) {
    const int t = kept[k];
    triangles_.row(k) = triangles.row(t);
    weights_[k] = weights[t];
    const Eigen::Vector3d p[3] = {vertices.row(triangles(t, 0)).transpose(), vertices.row(triangles(t, 1)).transpose(),
                                  vertices.row(triangles(t, 2)).transpose()};
    const Eigen::Vector3d cross = (p[1] - p[0]).cross(p[2] - p[0]);
    const double double_area = cross.norm();
    const Eigen::Vector3d normal = cross / double_area;
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d opposite = p[(c + 2) % 3] - p[(c + 1) % 3];
      corner_gradients_.block<1, 3>(k, 3 * c) = (normal.cross(opposite) / double_area).transpose();
    }
    weighted_areas_[k] = weights[t] * 0.5 * double_area;
  }
  mean_edge_length_ = edge_sum / (3.0 * num_kept);
  time_ = options.time_factor * mean_edge_length_ * mean_edge_length_;

  const SparseMatrix laplacian = weightedCotangentLaplacian(vertices_, triangles_, weights_, 0.0);
  const SparseMatrix mass = weightedBarycentricMass(vertices_, triangles_, weights_, 0.0);
  for (int v = 0; v < n; ++v) {
    if (!(mass.coeff(v, v) > 0)) {
      throw Error("HeatGeodesics: vertex " + std::to_string(v) +
                  " is in no usable triangle (unreferenced or only in degenerate faces); remove it first");
    }
  }
  heat_solver_.compute(mass + time_ * laplacian);
  if (heat_solver_.info() != Eigen::Success) {
    throw Error("HeatGeodesics: the factorisation of M + t L failed (t = " + std::to_string(time_) + ")");
  }
  // L + eps M with eps 1e-10 of the typical L_ii / M_ii: definite, and close enough to L that
  // the solution differs from the exact one by a constant per component (removed by the
  // shift) plus a relative error ~ eps / (first non-zero eigenvalue).
  const double scale = laplacian.diagonal().sum() / mass.diagonal().sum();
  poisson_solver_.compute(laplacian + (1e-10 * scale) * mass);
  if (poisson_solver_.info() != Eigen::Success) {
    throw Error("HeatGeodesics: the factorisation of the Poisson matrix L failed");
  }
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (int k = 0; k < num_kept; ++k) {
    for (int c = 1; c < 3; ++c) {
      const int a = findRoot(parent, triangles_(k, 0)), b = findRoot(parent, triangles_(k, c));
      if (a != b) parent[a] = b;
    }
  }
  component_.resize(n);
  std::vector<int> label(n, -1);
  for (int v = 0; v < n; ++v) {
    const int root = findRoot(parent, v);
    if (label[root] < 0) label[root] = num_components_++;
    component_[v] = label[root];
  }
}

Eigen::VectorXd HeatGeodesics::distances(const std::vector<int>& sources) const {
  const int n = numVertices();
  if (sources.empty()) throw Error("HeatGeodesics::distances: no source vertex given");
  Eigen::VectorXd delta = Eigen::VectorXd::Zero(n);
  for (std::size_t s = 0; s < sources.size(); ++s) {
    if (sources[s] < 0 || sources[s] >= n) {
      throw Error("HeatGeodesics::distances: source " + std::to_string(s) + " is vertex " + std::to_string(sources[s]) +
                  " but the shape has " + std::to_string(n) + " vertices");
    }
    delta[sources[s]] = 1.0;
  }
  const Eigen::VectorXd heat = heat_solver_.solve(delta);
  // Integrated divergence of the normalised field X = -grad u / |grad u|.
  Eigen::VectorXd divergence = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < triangles_.rows(); ++k) {
    Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
    for (int c = 0; c < 3; ++c)
      gradient += heat[triangles_(k, c)] * corner_gradients_.block<1, 3>(k, 3 * c).transpose();
    const double norm = gradient.norm();
    if (!(norm > 0)) continue;  // no heat reached this triangle (or a flat spot): X = 0
    const Eigen::Vector3d field = -gradient / norm;
    for (int c = 0; c < 3; ++c) {
      divergence[triangles_(k, c)] +=
          weighted_areas_[k] * field.dot(corner_gradients_.block<1, 3>(k, 3 * c).transpose());
    }
  }
  Eigen::VectorXd distance = poisson_solver_.solve(divergence);
  // Shift each component so that its smallest value at a source is zero.
  const double infinity = std::numeric_limits<double>::infinity();
  std::vector<double> offset(num_components_, infinity);
  for (int s : sources) offset[component_[s]] = std::min(offset[component_[s]], distance[s]);
  for (int v = 0; v < n; ++v) {
    const double shift = offset[component_[v]];
    distance[v] = std::isfinite(shift) ? distance[v] - shift : infinity;
  }
  return distance;
}

Eigen::VectorXd heatGeodesicDistances(const TriangleMesh& mesh, const std::vector<int>& sources,
                                      const HeatGeodesicOptions& options) {
  return HeatGeodesics(mesh, options).distances(sources);
}

Eigen::VectorXd heatGeodesicDistances(const PointCloud& cloud, const std::vector<int>& sources,
                                      const PointCloudLaplacianOptions& laplacian_options,
                                      const HeatGeodesicOptions& options) {
  return HeatGeodesics(cloud, laplacian_options, options).distances(sources);
}

}  // namespace humanfit
