// Connected components and vertex normals of a scan (helpers of preprocessScan).
#include <Eigen/Geometry>
#include <cmath>
#include <algorithm>
#include <numeric>
#include <vector>

#include "humanfit/core/kd_tree.h"
#include "humanfit/core/statistics.h"
#include "scan_preprocessing_internal.h"

namespace humanfit::preprocessing {
namespace {

// Union-find with path halving and union by size.
class DisjointSets {
 public:
  explicit DisjointSets(int count) : parent_(count), size_(count, 1) { std::iota(parent_.begin(), parent_.end(), 0); }
  int find(int a) {
    while (parent_[a] != a) {
      parent_[a] = parent_[parent_[a]];
      a = parent_[a];
    }
    return a;
  }
  void join(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
  }

 private:
  std::vector<int> parent_;
  std::vector<int> size_;
};

// Labels 0..C-1 for the sets of the vertices with used[v] (others -1).
Components labelSets(DisjointSets& sets, const std::vector<bool>& used) {
  const int n = static_cast<int>(used.size());
  Components components;
  components.label = Eigen::VectorXi::Constant(n, -1);
  std::vector<int> root_label(n, -1);
  for (int v = 0; v < n; ++v) {
    if (!used[v]) continue;
    const int root = sets.find(v);
    if (root_label[root] < 0) {
      root_label[root] = static_cast<int>(components.sizes.size());
      components.sizes.push_back(0);
    }
    components.label[v] = root_label[root];
    ++components.sizes[root_label[root]];
  }
  return components;
}

}  // namespace

Components meshComponents(const Triangles& faces, int num_vertices) {
  DisjointSets sets(num_vertices);
  std::vector<bool> used(num_vertices, false);
  for (int f = 0; f < faces.rows(); ++f) {
    for (int c = 0; c < 3; ++c) used[faces(f, c)] = true;
    sets.join(faces(f, 0), faces(f, 1));
    sets.join(faces(f, 0), faces(f, 2));
  }
  return labelSets(sets, used);
}

Components cloudComponents(const Points& points, double spacing_factor, int neighbors) {
  const int n = static_cast<int>(points.rows());
  std::vector<bool> used(n, true);
  DisjointSets sets(n);
  if (n >= 2) {
    const KdTree tree(points);
    NeighborDistances squared;
    const NeighborIndices nearest = tree.kNearestAll(points, neighbors + 1, &squared);
    // Column 0 is the point itself (or an exact duplicate at distance 0, which is as near).
    std::vector<double> spacing(n);
    for (int i = 0; i < n; ++i) spacing[i] = squared(i, 1);
    const double median_spacing = std::sqrt(median(std::move(spacing)));
    const double limit = spacing_factor * median_spacing;
    const double squared_limit = limit * limit;
    for (int i = 0; i < n; ++i) {
      for (int k = 1; k < nearest.cols(); ++k) {
        if (squared(i, k) <= squared_limit) sets.join(i, nearest(i, k));
      }
    }
  }
  return labelSets(sets, used);
}

double signedVolume(const Points& vertices, const Triangles& faces) {
  if (vertices.rows() == 0) return 0.0;
  const Eigen::RowVector3d centroid = vertices.colwise().mean();
  double volume = 0.0;
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const Eigen::Vector3d a = (vertices.row(faces(f, 0)) - centroid).transpose();
    const Eigen::Vector3d b = (vertices.row(faces(f, 1)) - centroid).transpose();
    const Eigen::Vector3d c = (vertices.row(faces(f, 2)) - centroid).transpose();
    volume += a.dot(b.cross(c));
  }
  return volume / 6.0;
}

}  // namespace humanfit::preprocessing
