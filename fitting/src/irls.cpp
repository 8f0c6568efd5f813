#include "humanfit/fitting/irls.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "humanfit/core/error.h"

namespace humanfit {
namespace {

// The noise scale of this iteration: the given one, or the MAD of the residuals (floored
// so that an exact fit does not give a zero scale).
double iterationSigma(const IrlsOptions& options, const Eigen::VectorXd& residuals, double extent) {
  if (options.sigma > 0.0) return options.sigma;
  return std::max(medianAbsoluteDeviationScale(residuals), 1e-12 * std::max(extent, 1e-300));
}

Eigen::VectorXd lossWeights(const RobustLoss& loss, const Eigen::VectorXd& residuals) {
  Eigen::VectorXd weights(residuals.size());
  for (Eigen::Index i = 0; i < residuals.size(); ++i) weights[i] = loss.weight(residuals[i]);
  return weights;
}

}  // namespace

LineIrlsResult fitLineIrls(const Eigen::VectorXd& x, const Eigen::VectorXd& y, const IrlsOptions& options) {
  validateIrlsOptions(options);
  if (x.size() != y.size()) {
    throw Error("fitLineIrls: x has " + std::to_string(x.size()) + " values but y has " + std::to_string(y.size()));
  }
  if (x.size() < 2) throw Error("fitLineIrls: need at least 2 points, got " + std::to_string(x.size()));
  const Eigen::Index n = x.size();
  Eigen::MatrixXd design(n, 2);
  design.col(0) = x;
  design.col(1).setOnes();
  const double extent = std::max(y.cwiseAbs().maxCoeff(), x.cwiseAbs().maxCoeff());
  LineIrlsResult result;
  result.weights = Eigen::VectorXd::Ones(n);
  Eigen::Vector2d parameters = Eigen::Vector2d::Zero();
  for (int iteration = 0; iteration <= options.max_iterations; ++iteration) {
    const Eigen::MatrixXd weighted = result.weights.asDiagonal() * design;
    const Eigen::Vector2d next = (design.transpose() * weighted).ldlt().solve(weighted.transpose() * y);
    const bool converged = iteration > 0 && (next - parameters).cwiseAbs().maxCoeff() <= options.tolerance * extent;
    parameters = next;
    const Eigen::VectorXd residuals = y - design * parameters;
    result.sigma = iterationSigma(options, residuals, extent);
    if (converged || iteration == options.max_iterations) break;
    result.weights = lossWeights(makeRobustLoss(options.loss, result.sigma), residuals);
    result.iterations = iteration + 1;
  }
  result.slope = parameters[0];
  result.intercept = parameters[1];
  return result;
}

PlaneIrlsResult fitPlaneIrls(const Points& points, const IrlsOptions& options) {
  validateIrlsOptions(options);
  if (points.rows() < 3) throw Error("fitPlaneIrls: need at least 3 points, got " + std::to_string(points.rows()));
  const double extent = points.cwiseAbs().maxCoeff();
  PlaneIrlsResult result;
  result.weights = Eigen::VectorXd::Ones(points.rows());
  for (int iteration = 0; iteration <= options.max_iterations; ++iteration) {
    const PlaneFit next = fitWeightedPlane(points, result.weights);
    const bool converged = iteration > 0 &&
                           std::abs(std::abs(next.normal.dot(result.plane.normal)) - 1.0) <= options.tolerance &&
                           (next.centroid - result.plane.centroid).cwiseAbs().maxCoeff() <= options.tolerance * extent;
    result.plane = next;
    const Eigen::VectorXd residuals = (points.rowwise() - next.centroid.transpose()) * next.normal;
    result.sigma = iterationSigma(options, residuals, extent);
    if (converged || iteration == options.max_iterations) break;
    result.weights = lossWeights(makeRobustLoss(options.loss, result.sigma), residuals);
    result.iterations = iteration + 1;
  }
  return result;
}

}  // namespace humanfit
