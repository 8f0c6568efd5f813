#pragma once
// Internal: the fitter's Ceres plumbing, not part of humanfit's API (docs/library.md).
//
// Residual blocks of the fit that read the body model evaluated by a
// BodyEvaluationCallback: one block per correspondence, so a robust loss applies per point.
//
// A correspondence pairs a model point m = sum_c w_c v_c (one vertex, or a point of a
// model triangle with barycentrics w) with a fixed target point q:
//   point-to-point  r = (m - q) / distance_scale                          (3 residuals)
//   point-to-plane  r = n . (m - q) / distance_scale, n a fixed unit normal (1 residual)
// Parameter blocks, in order: the influencing joints of the corners (ascending joint
// index, 3 values each), then the shape (if the callback has betas), the translation (3)
// and the scale (1). parameterBlocks() gives the matching pointers for AddResidualBlock.

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <vector>

#include "humanfit/fitting/internal/body_evaluation_callback.h"
#include "humanfit/fitting/model_point.h"

namespace humanfit {

class CorrespondenceCost : public ceres::CostFunction {
 public:
  // body must outlive the cost; its Jacobian vertices must include the corners.
  // normal: nullptr for point-to-point, else the unit plane normal (point-to-plane).
  CorrespondenceCost(const BodyEvaluationCallback& body, const ModelPoint& model_point, const Eigen::Vector3d& target,
                     const Eigen::Vector3d* normal, double distance_scale);

  // The parameter-block pointers in this cost's order.
  std::vector<double*> parameterBlocks(BodyParameterBlocks& blocks) const;

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  // For a joint block: which corner and which of its influencing-joint slots.
  struct JointTerm {
    int corner;
    int slot;
  };
  Eigen::Vector3d modelPoint() const;

  const BodyEvaluationCallback& body_;
  ModelPoint model_point_;
  Eigen::Vector3d target_;
  bool point_to_plane_;
  Eigen::Vector3d normal_;
  double inverse_scale_;
  std::vector<int> joints_;                    // joint of each joint block
  std::vector<std::vector<JointTerm>> terms_;  // per joint block
};

}  // namespace humanfit
