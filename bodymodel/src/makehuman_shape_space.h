#pragma once
// Private to humanfit_bodymodel: the PCA shape space of a population of registered bodies
// (SMPL's shape space is likewise a PCA of registered bodies; Loper et al. 2015, sec. 4).

#include <Eigen/Core>

namespace humanfit {
namespace makehuman {

struct ShapeSpace {
  // 3#V: the population mean, (x0, y0, z0, x1, ...).
  Eigen::VectorXd mean;
  // 3#V by K: column k = unit principal direction k times its standard deviation
  // sqrt(lambda_k / (N - 1)), so shape coefficients of the population are ~ N(0, I).
  // Columns are orthogonal to rounding (re-orthogonalised in double precision).
  Eigen::MatrixXd directions;
  // K: the norms of the columns of `directions` (metres), decreasing.
  Eigen::VectorXd standard_deviations;
  // K: lambda_k / sum of all eigenvalues, the fraction of the total variance.
  Eigen::VectorXd explained_variance;
};

// The mean of the rows of `bodies` (N by D) in double precision: D vector.
Eigen::VectorXd meanOfRows(const Eigen::MatrixXf& bodies);

// PCA of the rows of `bodies` (N by 3#V) about their mean, keeping `num_components`
// (<= N - 1) components. Computed from the N by N Gram matrix of the centred rows
// (accumulated in double precision, on two threads) with Eigen's SelfAdjointEigenSolver,
// which costs O(N^2 3#V) instead of O(N (3#V)^2) for the covariance.
ShapeSpace computeShapeSpace(const Eigen::MatrixXf& bodies, int num_components);

}  // namespace makehuman
}  // namespace humanfit
