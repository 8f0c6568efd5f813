#include "humanfit/spectral/map_conversion.h"

#include <nanoflann.hpp>
#include <string>

#include "humanfit/core/error.h"
#include "humanfit/core/parallel_for.h"

namespace humanfit {
namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// nanoflann dataset over the rows of a row-major matrix of any dimension (core's KdTree is 3D).
struct RowCloud {
  const RowMatrix& rows;
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(rows.rows()); }
  double kdtree_get_pt(std::size_t index, std::size_t dim) const { return rows(index, dim); }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using RowTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, RowCloud>, RowCloud, -1, int>;

}  // namespace

Eigen::VectorXi pointMapFromFunctionalMap(const Eigen::MatrixXd& functional_map,
                                          const Eigen::MatrixXd& source_eigenvectors,
                                          const Eigen::MatrixXd& target_eigenvectors, const Eigen::VectorXi* guess) {
  const int ks = static_cast<int>(functional_map.rows()), kt = static_cast<int>(functional_map.cols());
  if (ks < 1 || kt < 1 || ks > source_eigenvectors.cols() || kt > target_eigenvectors.cols()) {
    throw Error("pointMapFromFunctionalMap: the functional map is " + std::to_string(ks) + " x " + std::to_string(kt) +
                " but the bases have " + std::to_string(source_eigenvectors.cols()) + " (source) and " +
                std::to_string(target_eigenvectors.cols()) + " (target) columns");
  }
  const int num_source = static_cast<int>(source_eigenvectors.rows());
  const int num_target = static_cast<int>(target_eigenvectors.rows());
  if (guess) {
    if (guess->size() != num_source) {
      throw Error("pointMapFromFunctionalMap: the guess has " + std::to_string(guess->size()) +
                  " entries but the source has " + std::to_string(num_source) + " vertices");
    }
    if (num_source > 0 && (guess->minCoeff() < 0 || guess->maxCoeff() >= num_target)) {
      throw Error("pointMapFromFunctionalMap: the guess names a target vertex outside [0, " +
                  std::to_string(num_target) + ")");
    }
  }
  const RowMatrix embedding = target_eigenvectors.leftCols(kt) * functional_map.transpose();  // #V_t by ks
  const RowMatrix queries = source_eigenvectors.leftCols(ks);
  const RowCloud cloud{embedding};
  RowTree tree(ks, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  Eigen::VectorXi map(num_source);
  parallelFor(num_source, 256, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      int index = 0;
      double distance = 0;
      nanoflann::KNNResultSet<double, int> result(1);
      result.init(&index, &distance);
      if (guess) {
        // Only nearer points can replace the guess: the search prunes every box farther away.
        const int g = (*guess)[i];
        result.addPoint((embedding.row(g) - queries.row(i)).squaredNorm(), g);
      }
      tree.findNeighbors(result, queries.row(i).data(), nanoflann::SearchParams());
      map[i] = index;
    }
  });
  return map;
}

Eigen::MatrixXd functionalMapFromPointMap(const Eigen::VectorXi& point_map, const Eigen::MatrixXd& source_eigenvectors,
                                          const SparseMatrix& source_mass, int source_count,
                                          const Eigen::MatrixXd& target_eigenvectors, int target_count) {
  const int num_source = static_cast<int>(source_eigenvectors.rows());
  const int num_target = static_cast<int>(target_eigenvectors.rows());
  if (point_map.size() != num_source) {
    throw Error("functionalMapFromPointMap: the point map has " + std::to_string(point_map.size()) +
                " entries but the source has " + std::to_string(num_source) + " vertices");
  }
  if (source_count < 1 || source_count > source_eigenvectors.cols() || target_count < 1 ||
      target_count > target_eigenvectors.cols()) {
    throw Error("functionalMapFromPointMap: asked for a " + std::to_string(source_count) + " x " +
                std::to_string(target_count) + " map from bases of " + std::to_string(source_eigenvectors.cols()) +
                " and " + std::to_string(target_eigenvectors.cols()) + " columns");
  }
  Eigen::MatrixXd pulled(num_source, target_count);
  for (int i = 0; i < num_source; ++i) {
    const int j = point_map[i];
    if (j < 0 || j >= num_target) {
      throw Error("functionalMapFromPointMap: source vertex " + std::to_string(i) + " maps to " + std::to_string(j) +
                  " but the target has " + std::to_string(num_target) + " vertices");
    }
    pulled.row(i) = target_eigenvectors.row(j).head(target_count);
  }
  return source_eigenvectors.leftCols(source_count).transpose() * (source_mass * pulled);
}

}  // namespace humanfit
