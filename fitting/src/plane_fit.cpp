#include "humanfit/fitting/plane_fit.h"

#include <Eigen/Eigenvalues>

namespace humanfit {

double PlaneFit::planarity() const {
  const double total = eigenvalues.sum();
  if (!(total > 0.0)) return 0.0;
  return 1.0 - 3.0 * eigenvalues[0] / total;
}

PlaneFit fitWeightedPlane(const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>& points,
                          const Eigen::Ref<const Eigen::VectorXd>& weights) {
  PlaneFit plane;
  const double total = weights.sum();
  if (!(total > 0.0)) return plane;
  plane.centroid = (points.transpose() * weights) / total;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const Eigen::Vector3d d = points.row(i).transpose() - plane.centroid;
    scatter.noalias() += weights[i] * d * d.transpose();
  }
  scatter /= total;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
  plane.eigenvalues = solver.eigenvalues().cwiseMax(0.0);
  plane.normal = solver.eigenvectors().col(0).normalized();
  return plane;
}

}  // namespace humanfit
