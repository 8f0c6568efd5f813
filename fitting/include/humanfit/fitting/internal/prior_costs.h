#pragma once
// Internal: the fitter's Ceres plumbing, not part of humanfit's API (docs/library.md).
//
// Regulariser residual blocks of the fit over BodyParameterBlocks (one block per joint):
//   shape prior   r = sqrt(w) b                          (betas ~ N(0, I))
//   pose prior    r = sqrt(w) L (p - mu)                 (GaussianPosePrior, root excluded)
//                 or, with one weight per joint, rows 3k..3k+2 of L (p - mu) times sqrt(w_k)
//                 (for the diagonal default prior: each joint's own Gaussian, weighted)
//   joint limits  r_k = sqrt(w) outside_k(p_k), one cost per joint (JointLimits, soft)

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <vector>

#include "humanfit/bodymodel/pose_prior.h"

namespace humanfit {

// One block of num_shape values, num_shape residuals.
ceres::CostFunction* makeShapePriorCost(int num_shape, double weight);

// #J blocks of 3 values (joint 0 first), 3#J residuals. The prior must outlive the cost.
ceres::CostFunction* makePosePriorCost(const GaussianPosePrior& prior, double weight);
// The same with #J per-joint weights (>= 0, finite; throws humanfit::Error otherwise).
ceres::CostFunction* makePosePriorCost(const GaussianPosePrior& prior, const Eigen::VectorXd& joint_weights);

// One block (joint `joint`'s 3 values), 3 residuals. The limits must outlive the cost.
ceres::CostFunction* makeJointLimitCost(const JointLimits& limits, int joint, double weight);

}  // namespace humanfit
