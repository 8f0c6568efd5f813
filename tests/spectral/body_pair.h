#pragma once
// The body pair of the spectral matching tests: the default model's template and the same
// body in another pose and shape, with five landmarks on the rest template.
#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"

namespace humanfit::testing {

inline const BodyModel& defaultBodyModel() {
  static const BodyModel loaded = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  return loaded;
}

// Bent arms and legs, a turned head, four betas and a translation.
inline BodyParameters otherPoseAndShape() {
  const BodyModel& model = defaultBodyModel();
  BodyParameters parameters = BodyParameters::restPose(model);
  parameters.shape = Eigen::VectorXd::Zero(std::min(4, model.numShapeComponents()));
  parameters.shape.head(std::min(4, model.numShapeComponents())) << 1.2, -0.8, 0.6, 0.5;
  auto set = [&](const char* joint, double x, double y, double z) {
    parameters.pose.segment<3>(3 * model.jointIndex(joint)) = Eigen::Vector3d(x, y, z);
  };
  set("lowerarm_l", 0.0, 0.0, 0.7);
  set("lowerarm_r", 0.0, -0.5, 0.0);
  set("upperarm_l", 0.3, 0.0, 0.2);
  set("thigh_l", -0.5, 0.0, 0.0);
  set("calf_l", 0.6, 0.0, 0.0);
  set("thigh_r", 0.2, 0.0, 0.1);
  set("head", 0.2, 0.4, 0.0);
  parameters.translation = Eigen::Vector3d(0.3, -0.1, 0.2);
  return parameters;
}

// Head top, hands (extreme x), feet (lowest vertex on each side) of the rest template.
inline std::vector<int> templateLandmarks() {
  const Points& v = defaultBodyModel().template_vertices;
  int head = 0, left_hand = 0, right_hand = 0, left_foot = -1, right_foot = -1;
  for (int i = 0; i < v.rows(); ++i) {
    if (v(i, 1) > v(head, 1)) head = i;
    if (v(i, 0) > v(left_hand, 0)) left_hand = i;
    if (v(i, 0) < v(right_hand, 0)) right_hand = i;
    if (v(i, 0) > 0.02 && (left_foot < 0 || v(i, 1) < v(left_foot, 1))) left_foot = i;
    if (v(i, 0) < -0.02 && (right_foot < 0 || v(i, 1) < v(right_foot, 1))) right_foot = i;
  }
  return {head, left_hand, right_hand, left_foot, right_foot};
}

}  // namespace humanfit::testing
