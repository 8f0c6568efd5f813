#pragma once
// Weighted least-squares plane fit (weighted PCA), the building block of normal estimation
// and of the IRLS plane fit.

#include <Eigen/Core>

namespace humanfit {

struct PlaneFit {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // weighted mean of the points (on the plane)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   // unit normal (sign arbitrary)
  // Eigenvalues of the weighted scatter divided by the total weight, ascending: the
  // weighted variance across the plane first, then the two in-plane variances.
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();
  // 1 - 3 lambda0 / (lambda0 + lambda1 + lambda2): 1 for points on a plane, 0 for an
  // isotropic blob (the complement of Pauly's surface variation, scaled to 0..1).
  double planarity() const;
};

// Fits a plane to weighted points: the centroid is the weighted mean and the normal the
// eigenvector of the smallest eigenvalue of the centred weighted scatter, accumulated in
// double in two passes (centre first), so points far from the origin lose no precision.
// Inputs:
//   points   #P by 3 positions (any row-major or column-major dense matrix)
//   weights  #P non-negative weights; their sum must be positive
// Returns the plane; a degenerate input (fewer than 3 weighted points, collinear points)
// gives some unit normal orthogonal to what the points span.
PlaneFit fitWeightedPlane(const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>& points,
                          const Eigen::Ref<const Eigen::VectorXd>& weights);

}  // namespace humanfit
