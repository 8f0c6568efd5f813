#pragma once
// Private to humanfit_bodymodel: the body's pose (and optionally shape and translation)
// fitted so that chosen posed joints land on target positions. Used by retargeting, where
// the targets are a BVH skeleton's joints.
//
// Minimises, over pose p (3#J), translation t and, when fit_shape, betas b (Ceres,
// Levenberg-Marquardt, automatic derivatives through a joints-only forward pass):
//   sum_i |J_posed,k_i(p, b) + t - target_i|^2                     (metres)
//   + sum_k w_k^2 |p_k - p_start,k|^2 over non-root joints k           (keeps what positions
//                                                                     leave free: bone twist,
//                                                                     joints without targets;
//                                                                     w_k = pose_weight, or
//                                                                     held_joint_weight for
//                                                                     the held joints)
//   + limit_weight^2 |limit residuals of p|^2                        (JointLimits, soft)
//   + shape_weight^2 |b|^2
// Rest joints are linear in the betas: J(b) = J_0 + sum_j b_j D_j with D_j = R S_j.

#include <Eigen/Core>
#include <vector>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/pose_prior.h"

namespace humanfit {
namespace detail {

struct JointPositionFitOptions {
  double pose_weight = 0.01;  // metres per radian of change from the start
  // Joints whose start rotation is itself data to keep (retargeting: those driven by a BVH
  // joint at another place, such as CMU's trunk) and their weight.
  std::vector<int> held_joints;
  double held_joint_weight = 0.1;
  double limit_weight = 1.0;   // metres per radian outside the limits
  double shape_weight = 0.01;  // metres per beta
  int max_iterations = 50;
};

class JointPositionFit {
 public:
  // num_shape: betas that may be fitted (the model's first ones).
  JointPositionFit(const BodyModel& model, int num_shape);

  // targets: one row per entry of `joints` (model joint indices). pose (3#J), translation
  // and shape (num_shape values) are the start and receive the result; shape is only
  // changed when fit_shape. limits may be null (no limit term).
  void fit(const std::vector<int>& joints, const Points& targets, const JointLimits* limits, bool fit_shape,
           const JointPositionFitOptions& options, Eigen::VectorXd& pose, Eigen::Vector3d& translation,
           Eigen::VectorXd& shape) const;

  // Posed joints (#J by 3) for a pose, shape and translation, with scale 1.
  Points posedJoints(const Eigen::VectorXd& pose, const Eigen::VectorXd& shape,
                     const Eigen::Vector3d& translation) const;

  // Rest joints at `shape`, and their derivative D_b with respect to beta b.
  Points restJoints(const Eigen::VectorXd& shape) const;
  const Points& shapeDerivative(int b) const { return shape_derivatives_.at(b); }

 private:
  const BodyModel& model_;
  Points base_joints_;                     // J_0
  std::vector<Points> shape_derivatives_;  // D_j, #J by 3 each
};

}  // namespace detail
}  // namespace humanfit
