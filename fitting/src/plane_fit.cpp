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
  double total = 0.0;
  Eigen::Vector3d weighted_sum = Eigen::Vector3d::Zero();
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    total += weights[i];
    weighted_sum += weights[i] * points.row(i).transpose();
  }
  if (!(total > 0.0)) return plane;
  plane.centroid = weighted_sum / total;
  // Second pass: the six distinct entries of the centred weighted scatter.
  double xx = 0.0, xy = 0.0, xz = 0.0, yy = 0.0, yz = 0.0, zz = 0.0;
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const double x = points(i, 0) - plane.centroid.x(), y = points(i, 1) - plane.centroid.y(),
                 z = points(i, 2) - plane.centroid.z();
    const double w = weights[i];
    xx += w * x * x, xy += w * x * y, xz += w * x * z;
    yy += w * y * y, yz += w * y * z, zz += w * z * z;
  }
  Eigen::Matrix3d scatter;
  scatter << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  scatter /= total;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
  plane.eigenvalues = solver.eigenvalues().cwiseMax(0.0);
  plane.normal = solver.eigenvectors().col(0).normalized();
  return plane;
}

}  // namespace humanfit
