#pragma once
// Internal: the fitter's Ceres plumbing, not part of humanfit's API (docs/library.md).
//
// Residual blocks of the fit that read the body model evaluated by a
// BodyEvaluationCallback. One block holds every pair of one data term whose model points
// move with the same joints, so a round of the fit has a few hundred blocks instead of one
// per pair (Ceres' per-block work, its J^T J structure above all, is then small).
//
// A correspondence pairs a model point m = sum_c w_c v_c (one vertex, or a point of a
// model triangle with barycentrics w) with a fixed target point q:
//   point-to-point  r = (m - q) / distance_scale                          (3 values)
//   point-to-plane  r = n . (m - q) / distance_scale, n a fixed unit normal (1 value)
// With pair weight a and the data term's robust loss rho on s = |r|^2 (robust_loss.h),
// a pair's cost is a rho(s) / 2. Ceres applies a loss to a whole block, so a block writes
// what Ceres' own loss handling (ceres/internal/corrector.cc, for rho'' <= 0 as every loss
// of the zoo has) would make of each pair: the rows sqrt(a rho'(s)) r with Jacobian
// sqrt(a rho'(s)) dr/dx, the Gauss-Newton model of iteratively reweighted least squares,
// and one last row sqrt(sum of a (rho(s) - rho'(s) s)) with a zero Jacobian, so that the
// block's cost is the robust cost sum a rho(s) / 2 and its gradient the robust gradient.
// Parameter blocks, in order: the group's joints (ascending joint index, 3 values each),
// then the shape (if the callback has betas), the translation (3) and the scale (1).
// Residuals: 1 (point-to-plane) or 3 per pair in order, then the last row.
// parameterBlocks() gives the matching pointers for AddResidualBlock.

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <vector>

#include "humanfit/fitting/internal/body_evaluation_callback.h"
#include "humanfit/fitting/model_point.h"
#include "humanfit/fitting/robust_loss.h"

namespace humanfit {

// The ascending union of the influencing joints of a model point's corners.
std::vector<int> jointsMoving(const BodyEvaluationCallback& body, const ModelPoint& model_point);

class CorrespondenceGroupCost : public ceres::CostFunction {
 public:
  // An empty group of pairs moved by `joints` (a superset of jointsMoving of each pair's
  // model point). body must outlive the cost; its Jacobian vertices must include every
  // pair's corners.
  CorrespondenceGroupCost(const BodyEvaluationCallback& body, std::vector<int> joints, const RobustLoss& loss,
                          bool point_to_plane, double distance_scale);

  // Adds a pair of weight a > 0; normal is its unit plane normal (read when point-to-plane).
  void addPair(const ModelPoint& model_point, const Eigen::Vector3d& target, const Eigen::Vector3d& normal,
               double weight);
  int numPairs() const { return static_cast<int>(pairs_.size()); }

  // The parameter-block pointers in this cost's order.
  std::vector<double*> parameterBlocks(BodyParameterBlocks& blocks) const;

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  struct Pair {
    ModelPoint model_point;
    Eigen::Vector3d target;
    Eigen::Vector3d normal;
    double weight;  // a
  };
  // The pair's residuals before weighting (r above, 1 or 3 values) and their Jacobian with
  // respect to the model point (the top 1 or 3 rows of `rows`); returns their count.
  int rawResidual(const Pair& pair, double* r, Eigen::Matrix3d& rows) const;
  // Evaluate for pairs of Rows residuals each (1: point-to-plane, 3: point-to-point).
  template <int Rows>
  void evaluatePairs(double* residuals, double** jacobians) const;

  const BodyEvaluationCallback& body_;
  std::vector<int> joints_;
  RobustLoss loss_;
  bool point_to_plane_;
  double inverse_scale_;
  std::vector<Pair> pairs_;
};

}  // namespace humanfit
