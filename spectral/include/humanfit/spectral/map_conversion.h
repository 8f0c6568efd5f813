#pragma once
// Conversions between point-to-point maps and functional maps (convention of
// functional_map.h: pi sends source vertices to target vertices, C = Phi_s^T M_s Pi Phi_t
// is k_s by k_t).

#include <Eigen/Core>

#include "humanfit/spectral/eigenpairs.h"

namespace humanfit {

// The point map of a functional map: for each source vertex x, the target vertex y whose
// aligned embedding row (Phi_t C^T)(y) is nearest to Phi_s(x) (Euclidean, exact k-d tree
// search in k_s dimensions; Ovsjanikov et al. 2012 sec. 6.1, the ZoomOut convention).
// Inputs:
//   functional_map       C, k_s by k_t with k_s <= source columns, k_t <= target columns
//   source_eigenvectors  #V_s by >= k_s (only the first k_s columns are used)
//   target_eigenvectors  #V_t by >= k_t
//   guess                (optional) #V_s target vertices near each answer, such as the map
//                        of the previous ZoomOut step: the search starts from each guess's
//                        distance, which prunes most of the tree; the answer is the same
// Returns #V_s target vertex indices.
// Throws humanfit::Error on sizes that do not fit or a guess out of range.
Eigen::VectorXi pointMapFromFunctionalMap(const Eigen::MatrixXd& functional_map,
                                          const Eigen::MatrixXd& source_eigenvectors,
                                          const Eigen::MatrixXd& target_eigenvectors,
                                          const Eigen::VectorXi* guess = nullptr);

// The functional map of a point map by M-weighted projection: C = Phi_s^T M_s Phi_t[pi]
// (k_s by k_t: the first k_s / k_t columns).
// Throws humanfit::Error when the map's size is not #V_s or an entry is outside [0, #V_t).
Eigen::MatrixXd functionalMapFromPointMap(const Eigen::VectorXi& point_map, const Eigen::MatrixXd& source_eigenvectors,
                                          const SparseMatrix& source_mass, int source_count,
                                          const Eigen::MatrixXd& target_eigenvectors, int target_count);

}  // namespace humanfit
