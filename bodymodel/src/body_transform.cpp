#include "humanfit/bodymodel/body_transform.h"

#include <Eigen/Geometry>

#include "humanfit/bodymodel/rotation.h"

namespace humanfit {

BodyParameters transformBodyParameters(const BodyModel& model, const BodyParameters& parameters,
                                       const Eigen::Matrix3d& rotation, double scale,
                                       const Eigen::Vector3d& translation) {
  ForwardOptions joints_only;
  joints_only.use_pose_blend_shapes = false;
  joints_only.compute_vertices = false;
  const BodyState<double> state = evaluateBody(model, parameters, joints_only);
  const Eigen::Vector3d root_joint = state.rest_joints.row(0).transpose();
  const Eigen::AngleAxisd root(rotation * axisAngleToRotation(parameters.pose.data()));
  BodyParameters result = parameters;
  result.pose.head<3>() = root.angle() * root.axis();
  result.scale = scale * parameters.scale;
  result.translation =
      scale * rotation * parameters.translation + translation + result.scale * (rotation * root_joint - root_joint);
  return result;
}

}  // namespace humanfit
