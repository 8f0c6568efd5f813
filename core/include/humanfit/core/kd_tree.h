#pragma once
// Exact nearest-neighbour queries on a fixed set of 3D points: a k-d tree (nanoflann)
// over the tree's own copy of the points.
//
// All query functions are const and safe to call from several threads at once.
// Distances are Euclidean and returned squared (in square metres), as nanoflann
// computes them; radii are given in metres (not squared).

#include <humanfit/core/mesh.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace humanfit {

// #Q by k matrix of point indices, one row per query.
using NeighborIndices = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
// #Q by k matrix of squared distances matching NeighborIndices.
using NeighborDistances = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

class KdTree {
 public:
  // Builds the tree over a copy of the points.
  // Inputs:
  //   points     #P by 3 point positions, #P >= 1, all finite
  //   leaf_size  maximum number of points per leaf (>= 1); 10 suits 3D queries
  // Throws humanfit::Error on an empty set, a non-finite point (its index is named)
  // or leaf_size < 1.
  explicit KdTree(const Points& points, int leaf_size = 10);
  // The tree over a mesh's vertices / a point cloud's points (same rules).
  explicit KdTree(const TriangleMesh& mesh, int leaf_size = 10);
  explicit KdTree(const PointCloud& cloud, int leaf_size = 10);
  ~KdTree();
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  // Number of points in the tree (#P).
  int size() const;
  // The tree's copy of the points, #P by 3.
  const Points& points() const;

  // Index of the point closest to query; if squared_distance is given it receives
  // the squared distance to that point. Throws humanfit::Error on a non-finite query.
  int nearest(const Eigen::Vector3d& query, double* squared_distance = nullptr) const;

  // The min(k, #P) points closest to query, nearest first.
  // Outputs (resized):
  //   indices            min(k, #P) point indices
  //   squared_distances  their squared distances, ascending
  // Throws humanfit::Error if k <= 0 or the query is not finite.
  void kNearest(const Eigen::Vector3d& query, int k, std::vector<int>& indices,
                std::vector<double>& squared_distances) const;

  // kNearest without allocating, for hot loops (one call per point of a large cloud):
  // writes the min(k, #P) nearest points into caller-provided arrays and returns how many.
  // Outputs:
  //   indices            at least min(k, #P) entries; point indices, nearest first
  //   squared_distances  at least min(k, #P) entries; their squared distances, ascending
  // Throws humanfit::Error if k <= 0 or the query is not finite.
  int kNearest(const Eigen::Vector3d& query, int k, int* indices, double* squared_distances) const;

  // All points whose distance to query is strictly less than radius, nearest first.
  // radius is a distance in metres, NOT squared (the wrapper squares it for nanoflann).
  // Outputs (resized): indices and squared distances as in kNearest.
  // Throws humanfit::Error if radius is negative or not finite, or the query is not finite.
  void radiusSearch(const Eigen::Vector3d& query, double radius, std::vector<int>& indices,
                    std::vector<double>& squared_distances) const;

  // nearest() for every row of queries (#Q by 3), computed on several threads.
  // Returns #Q nearest point indices; squared_distances (if given) is resized to #Q.
  // Throws humanfit::Error naming the first non-finite query row.
  Eigen::VectorXi nearestIndices(const Points& queries, Eigen::VectorXd* squared_distances = nullptr) const;

  // kNearest() for every row of queries (#Q by 3), computed on several threads.
  // Returns #Q by min(k, #P) indices, each row nearest first; squared_distances (if
  // given) is resized to the same shape. Throws as kNearest and nearestIndices.
  NeighborIndices kNearestAll(const Points& queries, int k, NeighborDistances* squared_distances = nullptr) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace humanfit
