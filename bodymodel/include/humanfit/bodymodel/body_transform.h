#pragma once
// A similarity transform of the whole posed body, expressed in the body's own parameters.

#include <Eigen/Core>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/forward.h"

namespace humanfit {

// Parameters whose posed body is  scale * rotation * posed(parameters) + translation.
// The root rotates about the rest root joint J_0 of the parameters' shape (forward.h), so
//   root'  = rotation * root,  scale' = scale * scale_0,
//   t'     = scale * rotation * t_0 + translation + scale' * (rotation * J_0 - J_0).
// Inputs: rotation a proper rotation matrix, scale > 0.
BodyParameters transformBodyParameters(const BodyModel& model, const BodyParameters& parameters,
                                       const Eigen::Matrix3d& rotation, double scale,
                                       const Eigen::Vector3d& translation);

}  // namespace humanfit
