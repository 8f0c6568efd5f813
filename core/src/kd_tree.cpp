#include <humanfit/core/kd_tree.h>

#include <humanfit/core/error.h>

#include <nanoflann.hpp>

#include <cmath>
#include <cstdint>
#include <sstream>
#include <utility>

#include "humanfit/core/parallel_for.h"

namespace humanfit {
namespace {

// Queries per thread below which a batch runs on the calling thread.
constexpr int kMinQueriesPerThread = 2048;

// nanoflann's view of a Points matrix (the dataset adaptor interface of nanoflann 1.4).
struct PointsAdaptor {
  const Points& points;
  size_t kdtree_get_point_count() const { return static_cast<size_t>(points.rows()); }
  double kdtree_get_pt(uint32_t index, size_t dimension) const {
    return points(index, static_cast<Eigen::Index>(dimension));
  }
  // No precomputed bounding box: nanoflann computes it.
  template <class BoundingBox>
  bool kdtree_get_bbox(BoundingBox&) const {
    return false;
  }
};

using Metric = nanoflann::L2_Simple_Adaptor<double, PointsAdaptor, double, uint32_t>;
using Index = nanoflann::KDTreeSingleIndexAdaptor<Metric, PointsAdaptor, 3, uint32_t>;

std::string formatPoint(const Eigen::Vector3d& point) {
  std::ostringstream text;
  text << "(" << point.x() << ", " << point.y() << ", " << point.z() << ")";
  return text.str();
}

void checkQuery(const Eigen::Vector3d& query) {
  if (!query.allFinite()) {
    throw Error("KdTree: the query point " + formatPoint(query) + " is not finite");
  }
}

void checkQueries(const Points& queries) {
  for (Eigen::Index row = 0; row < queries.rows(); ++row) {
    if (!queries.row(row).allFinite()) {
      throw Error("KdTree: query " + std::to_string(row) + " " + formatPoint(queries.row(row).transpose()) +
                  " is not finite");
    }
  }
}

void checkK(int k) {
  if (k <= 0) {
    throw Error("KdTree: the number of neighbours k must be at least 1, got " + std::to_string(k));
  }
}

}  // namespace

struct KdTree::Impl {
  Points points;
  PointsAdaptor adaptor{points};
  std::unique_ptr<Index> index;

  // k is already clamped to [1, #P]; the buffers hold at least k entries.
  int kNearest(const Eigen::Vector3d& query, int k, uint32_t* indices, double* squared_distances) const {
    nanoflann::KNNResultSet<double, uint32_t> result(static_cast<size_t>(k));
    result.init(indices, squared_distances);
    index->findNeighbors(result, query.data(), nanoflann::SearchParams());
    return static_cast<int>(result.size());
  }
};

KdTree::KdTree(const Points& points, int leaf_size) : impl_(std::make_unique<Impl>()) {
  if (points.rows() == 0) {
    throw Error("KdTree: cannot build a k-d tree over an empty point set (0 points given)");
  }
  if (leaf_size < 1) {
    throw Error("KdTree: leaf_size must be at least 1, got " + std::to_string(leaf_size));
  }
  for (Eigen::Index row = 0; row < points.rows(); ++row) {
    if (!points.row(row).allFinite()) {
      throw Error("KdTree: point " + std::to_string(row) + " " + formatPoint(points.row(row).transpose()) +
                  " is not finite; remove or repair non-finite points before building the tree");
    }
  }
  impl_->points = points;
  impl_->index = std::make_unique<Index>(3, impl_->adaptor,
                                         nanoflann::KDTreeSingleIndexAdaptorParams(static_cast<size_t>(leaf_size)));
}

KdTree::KdTree(const TriangleMesh& mesh, int leaf_size) : KdTree(mesh.vertices, leaf_size) {}

KdTree::KdTree(const PointCloud& cloud, int leaf_size) : KdTree(cloud.points, leaf_size) {}

KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

int KdTree::size() const { return static_cast<int>(impl_->points.rows()); }

const Points& KdTree::points() const { return impl_->points; }

int KdTree::nearest(const Eigen::Vector3d& query, double* squared_distance) const {
  checkQuery(query);
  uint32_t index = 0;
  double distance = 0.0;
  impl_->kNearest(query, 1, &index, &distance);
  if (squared_distance) *squared_distance = distance;
  return static_cast<int>(index);
}

void KdTree::kNearest(const Eigen::Vector3d& query, int k, std::vector<int>& indices,
                      std::vector<double>& squared_distances) const {
  checkK(k);
  checkQuery(query);
  const int count = std::min(k, size());
  std::vector<uint32_t> found(static_cast<size_t>(count));
  squared_distances.resize(static_cast<size_t>(count));
  impl_->kNearest(query, count, found.data(), squared_distances.data());
  indices.assign(found.begin(), found.end());
}

int KdTree::kNearest(const Eigen::Vector3d& query, int k, int* indices, double* squared_distances) const {
  checkK(k);
  checkQuery(query);
  // int and uint32_t are the signed and unsigned variants of one type, so nanoflann may
  // write its uint32_t indices straight into the int array (same size, aliasing allowed).
  static_assert(sizeof(int) == sizeof(uint32_t), "int must be 32 bits");
  return impl_->kNearest(query, std::min(k, size()), reinterpret_cast<uint32_t*>(indices), squared_distances);
}

void KdTree::radiusSearch(const Eigen::Vector3d& query, double radius, std::vector<int>& indices,
                          std::vector<double>& squared_distances) const {
  if (!std::isfinite(radius) || radius < 0.0) {
    throw Error("KdTree: the search radius must be a finite distance >= 0 (metres), got " + std::to_string(radius));
  }
  checkQuery(query);
  // nanoflann's L2 metrics compare squared distances, so its "radius" is squared.
  std::vector<std::pair<uint32_t, double>> found;
  nanoflann::SearchParams parameters;
  parameters.sorted = true;
  impl_->index->radiusSearch(query.data(), radius * radius, found, parameters);
  indices.resize(found.size());
  squared_distances.resize(found.size());
  for (size_t i = 0; i < found.size(); ++i) {
    indices[i] = static_cast<int>(found[i].first);
    squared_distances[i] = found[i].second;
  }
}

Eigen::VectorXi KdTree::nearestIndices(const Points& queries, Eigen::VectorXd* squared_distances) const {
  checkQueries(queries);
  const int count = static_cast<int>(queries.rows());
  Eigen::VectorXi indices(count);
  Eigen::VectorXd distances(count);
  parallelFor(count, kMinQueriesPerThread, [&](int begin, int end) {
    for (int q = begin; q < end; ++q) {
      uint32_t index = 0;
      impl_->kNearest(queries.row(q).transpose(), 1, &index, &distances[q]);
      indices[q] = static_cast<int>(index);
    }
  });
  if (squared_distances) *squared_distances = std::move(distances);
  return indices;
}

NeighborIndices KdTree::kNearestAll(const Points& queries, int k, NeighborDistances* squared_distances) const {
  checkK(k);
  checkQueries(queries);
  const int count = static_cast<int>(queries.rows());
  const int columns = std::min(k, size());
  NeighborIndices indices(count, columns);
  NeighborDistances distances(count, columns);
  parallelFor(count, kMinQueriesPerThread, [&](int begin, int end) {
    std::vector<uint32_t> found(static_cast<size_t>(columns));
    for (int q = begin; q < end; ++q) {
      impl_->kNearest(queries.row(q).transpose(), columns, found.data(), distances.row(q).data());
      for (int j = 0; j < columns; ++j) indices(q, j) = static_cast<int>(found[j]);
    }
  });
  if (squared_distances) *squared_distances = std::move(distances);
  return indices;
}

}  // namespace humanfit
