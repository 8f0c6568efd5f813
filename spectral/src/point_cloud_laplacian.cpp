#include "humanfit/spectral/point_cloud_laplacian.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "humanfit/core/error.h"
#include "humanfit/core/mesh_checks.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/core/parallel_for.h"

namespace humanfit {
namespace {

using Triple = std::array<int, 3>;

// A convex polygon in the tangent plane, each vertex tagged with the label of the edge that
// starts at it: a neighbour's local index (>= 0) for a bisector edge, -1 for the initial square.
struct CellVertex {
  Eigen::Vector2d position;
  int edge_label;
};

// Clips the cell with the half-plane x . q <= |q|^2 / 2 (the side of the bisector of the
// origin and q that contains the origin), labelling the new edge `label` (Sutherland-Hodgman).
void clipCell(std::vector<CellVertex>& cell, std::vector<CellVertex>& scratch, const Eigen::Vector2d& q, int label) {
  const double offset = 0.5 * q.squaredNorm();
  scratch.clear();
  const std::size_t count = cell.size();
  for (std::size_t i = 0; i < count; ++i) {
    const CellVertex& a = cell[i];
    const CellVertex& b = cell[(i + 1) % count];
    const double side_a = a.position.dot(q) - offset, side_b = b.position.dot(q) - offset;
    const bool inside_a = side_a <= 0, inside_b = side_b <= 0;
    if (inside_a) scratch.push_back(a);
    if (inside_a != inside_b) {
      const Eigen::Vector2d crossing = a.position + (side_a / (side_a - side_b)) * (b.position - a.position);
      // Leaving the half-plane: the new edge runs along the bisector; entering: along a's edge.
      scratch.push_back({crossing, inside_a ? label : a.edge_label});
    }
  }
  cell.swap(scratch);
}

// Unit normal of the neighbourhood by PCA: eigenvector of the smallest eigenvalue of the
// covariance of the points (the centre and its neighbours).
Eigen::Vector3d pcaNormal(const Points& points, int centre, const int* neighbors, int count) {
  Eigen::Vector3d mean = points.row(centre).transpose();
  for (int j = 0; j < count; ++j) mean += points.row(neighbors[j]).transpose();
  mean /= (count + 1);
  Eigen::Matrix3d covariance = (points.row(centre).transpose() - mean) * (points.row(centre) - mean.transpose());
  for (int j = 0; j < count; ++j) {
    const Eigen::Vector3d d = points.row(neighbors[j]).transpose() - mean;
    covariance += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  return solver.eigenvectors().col(0).normalized();
}

void validate(const PointCloud& cloud, const PointCloudLaplacianOptions& options) {
  validatePointCloudLaplacianOptions(options);
  const int n = cloud.numPoints();
  if (n < options.neighbors + 1) {
    throw Error("pointCloudLaplacian: the cloud has " + std::to_string(n) + " points, fewer than neighbors + 1 = " +
                std::to_string(options.neighbors + 1) + "; give more points or lower neighbors");
  }
  for (int i = 0; i < n; ++i) {
    if (!cloud.points.row(i).allFinite()) {
      throw Error("pointCloudLaplacian: point " + std::to_string(i) + " has a non-finite coordinate");
    }
  }
  if (options.use_normals && cloud.hasNormals()) {
    if (cloud.normals.rows() != n) {
      throw Error("pointCloudLaplacian: the cloud has " + std::to_string(n) + " points but " +
                  std::to_string(cloud.normals.rows()) + " normals; give one normal per point or none");
    }
    for (int i = 0; i < n; ++i) {
      if (!cloud.normals.row(i).allFinite() || !(cloud.normals.row(i).norm() > 0)) {
        throw Error("pointCloudLaplacian: normal " + std::to_string(i) + " is not finite or is zero");
      }
    }
  }
}

void validateTriangles(const Points& vertices, const Triangles& triangles, const Eigen::VectorXd& weights,
                       const char* context) {
  if (weights.size() != triangles.rows()) {
    throw Error(std::string(context) + ": " + std::to_string(triangles.rows()) + " triangles but " +
                std::to_string(weights.size()) + " weights");
  }
  requireFaceIndicesInRange(triangles, vertices.rows(), std::string(context) + ": ");
}

}  // namespace

SparseMatrix weightedCotangentLaplacian(const Points& vertices, const Triangles& triangles,
                                        const Eigen::VectorXd& weights, double minimum_face_quality,
                                        int* negative_weight_edges) {
  validateTriangles(vertices, triangles, weights, "weightedCotangentLaplacian");
  const int n = static_cast<int>(vertices.rows());
  // Off-diagonal weights w_ij = weight (cot a + cot b) / 2 summed per edge (i < j).
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(3 * triangles.rows());
  for (int t = 0; t < triangles.rows(); ++t) {
    const Eigen::Vector3d p[3] = {vertices.row(triangles(t, 0)).transpose(), vertices.row(triangles(t, 1)).transpose(),
                                  vertices.row(triangles(t, 2)).transpose()};
    if (triangleQuality(p[0], p[1], p[2]) < minimum_face_quality) continue;
    const double double_area = (p[1] - p[0]).cross(p[2] - p[0]).norm();
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d& o = p[c];
      const Eigen::Vector3d& a = p[(c + 1) % 3];
      const Eigen::Vector3d& b = p[(c + 2) % 3];
      const double cotangent = (a - o).dot(b - o) / double_area;
      const int i = triangles(t, (c + 1) % 3), j = triangles(t, (c + 2) % 3);
      entries.emplace_back(std::min(i, j), std::max(i, j), 0.5 * weights[t] * cotangent);
    }
  }
  SparseMatrix upper(n, n);
  upper.setFromTriplets(entries.begin(), entries.end());
  int negative = 0;
  std::vector<Eigen::Triplet<double>> full;
  full.reserve(4 * upper.nonZeros());
  Eigen::VectorXd diagonal = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < upper.outerSize(); ++k) {
    for (SparseMatrix::InnerIterator it(upper, k); it; ++it) {
      if (it.row() == it.col()) continue;
      if (it.value() < 0) ++negative;
      full.emplace_back(it.row(), it.col(), -it.value());
      full.emplace_back(it.col(), it.row(), -it.value());
      diagonal[it.row()] += it.value();
      diagonal[it.col()] += it.value();
    }
  }
  for (int i = 0; i < n; ++i) full.emplace_back(i, i, diagonal[i]);
  SparseMatrix laplacian(n, n);
  laplacian.setFromTriplets(full.begin(), full.end());
  if (negative_weight_edges) *negative_weight_edges = negative;
  return laplacian;
}

SparseMatrix weightedBarycentricMass(const Points& vertices, const Triangles& triangles, const Eigen::VectorXd& weights,
                                     double minimum_face_quality) {
  validateTriangles(vertices, triangles, weights, "weightedBarycentricMass");
  const int n = static_cast<int>(vertices.rows());
  Eigen::VectorXd areas = Eigen::VectorXd::Zero(n);
  for (int t = 0; t < triangles.rows(); ++t) {
    const Eigen::Vector3d a = vertices.row(triangles(t, 0)).transpose(), b = vertices.row(triangles(t, 1)).transpose(),
                          c = vertices.row(triangles(t, 2)).transpose();
    if (triangleQuality(a, b, c) < minimum_face_quality) continue;
    const double third = weights[t] * (b - a).cross(c - a).norm() / 6.0;
    for (int k = 0; k < 3; ++k) areas[triangles(t, k)] += third;
  }
  SparseMatrix mass(n, n);
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(n);
  for (int i = 0; i < n; ++i) entries.emplace_back(i, i, areas[i]);
  mass.setFromTriplets(entries.begin(), entries.end());
  return mass;
}

PointCloudOperators pointCloudLaplacian(const PointCloud& cloud, const PointCloudLaplacianOptions& options) {
  validate(cloud, options);
  const int n = cloud.numPoints();
  const int k = options.neighbors;
  const bool given_normals = options.use_normals && cloud.hasNormals();
  const KdTree tree(cloud.points);
  PointCloudOperators result;
  result.normals.resize(n, 3);
  std::vector<std::vector<Triple>> rings(n);
  std::vector<double> nearest(n, 0.0);
  parallelFor(n, 256, [&](int begin, int end) {
    std::vector<int> found(k + 1), neighbors(k + 1);
    std::vector<double> squared(k + 1);
    std::vector<Eigen::Vector2d> projected(k);
    std::vector<CellVertex> cell, scratch;
    for (int i = begin; i < end; ++i) {
      const Eigen::Vector3d centre = cloud.points.row(i).transpose();
      const int count_found = tree.kNearest(centre, k + 1, found.data(), squared.data());
      // The k nearest other points (a duplicate of the centre may come before it).
      int count = 0;
      double nearest_squared = -1;
      for (int j = 0; j < count_found && count < k; ++j) {
        if (found[j] == i) continue;
        if (nearest_squared < 0) nearest_squared = squared[j];
        neighbors[count++] = found[j];
      }
      nearest[i] = std::sqrt(std::max(0.0, nearest_squared));
      Eigen::Vector3d normal = given_normals ? Eigen::Vector3d(cloud.normals.row(i).transpose()).normalized()
                                             : pcaNormal(cloud.points, i, neighbors.data(), count);
      result.normals.row(i) = normal.transpose();
      const Eigen::Vector3d u = normal.unitOrthogonal(), v = normal.cross(u);
      double radius = 0;
      for (int j = 0; j < count; ++j) {
        const Eigen::Vector3d d = cloud.points.row(neighbors[j]).transpose() - centre;
        projected[j] = Eigen::Vector2d(d.dot(u), d.dot(v));
        radius = std::max(radius, projected[j].norm());
      }
      if (!(radius > 0)) continue;  // all neighbours coincide with the centre: no triangle
      // Voronoi cell of the centre among the projected neighbours, inside a square of half-size radius.
      cell = {{{-radius, -radius}, -1}, {{radius, -radius}, -1}, {{radius, radius}, -1}, {{-radius, radius}, -1}};
      double cell_radius = std::sqrt(2.0) * radius;
      for (int j = 0; j < count; ++j) {
        const double distance = projected[j].norm();
        if (distance < 1e-9 * radius || 0.5 * distance > cell_radius) continue;  // coincident / cannot clip
        clipCell(cell, scratch, projected[j], j);
        cell_radius = 0;
        for (const CellVertex& corner : cell) cell_radius = std::max(cell_radius, corner.position.norm());
      }
      // Consecutive bisector edges j, l meet at the circumcentre of (centre, j, l).
      const std::size_t size = cell.size();
      for (std::size_t c = 0; c < size; ++c) {
        const CellVertex& next = cell[(c + 1) % size];
        const int j = cell[c].edge_label, l = next.edge_label;
        if (j < 0 || l < 0 || j == l || next.position.norm() > 0.5 * radius) continue;
        Triple triple = {i, neighbors[j], neighbors[l]};
        std::sort(triple.begin(), triple.end());
        rings[i].push_back(triple);
      }
    }
  });
  std::vector<Triple> all;
  for (const auto& ring : rings) all.insert(all.end(), ring.begin(), ring.end());
  std::sort(all.begin(), all.end());
  std::vector<Triple> distinct;
  std::vector<int> appearances;
  for (const Triple& triple : all) {
    if (!distinct.empty() && distinct.back() == triple) {
      ++appearances.back();
    } else {
      distinct.push_back(triple);
      appearances.push_back(1);
    }
  }
  result.triangles.resize(static_cast<int>(distinct.size()), 3);
  result.triangle_weights.resize(static_cast<int>(distinct.size()));
  for (std::size_t t = 0; t < distinct.size(); ++t) {
    for (int c = 0; c < 3; ++c) result.triangles(t, c) = distinct[t][c];
    result.triangle_weights[t] = appearances[t] / 3.0;
  }
  result.summary.local_triangles = static_cast<int>(distinct.size());
  result.summary.triangle_appearances = static_cast<int>(all.size());
  for (std::size_t t = 0; t < distinct.size(); ++t) {
    const Eigen::Vector3d a = cloud.points.row(distinct[t][0]).transpose(),
                          b = cloud.points.row(distinct[t][1]).transpose(),
                          c = cloud.points.row(distinct[t][2]).transpose();
    if (triangleQuality(a, b, c) < options.minimum_face_quality) ++result.summary.dropped_triangles;
  }
  double spacing = 0;
  for (double d : nearest) spacing += d;
  result.summary.mean_spacing = spacing / n;
  result.laplacian = weightedCotangentLaplacian(cloud.points, result.triangles, result.triangle_weights,
                                                options.minimum_face_quality, &result.summary.negative_weight_edges);
  result.mass =
      weightedBarycentricMass(cloud.points, result.triangles, result.triangle_weights, options.minimum_face_quality);
  for (int i = 0; i < n; ++i) {
    if (!(result.mass.coeff(i, i) > 0)) {
      throw Error("pointCloudLaplacian: point " + std::to_string(i) +
                  " lies in no usable local triangle (isolated, duplicated or on a degenerate neighbourhood); "
                  "remove duplicate points and outliers, or raise neighbors (now " +
                  std::to_string(k) + ")");
    }
  }
  return result;
}

}  // namespace humanfit
