#pragma once
// A body model of SMPL's size (6890 vertices, 24 joints with SMPL's kinematic tree, 10
// shape components, dense pose blend shapes 20670 x 207) filled with random data, for
// timing: the forward pass costs the same whatever the numbers are.
#include <Eigen/SparseCore>
#include <random>

#include "humanfit/bodymodel/body_model.h"

namespace humanfit::bench {

inline BodyModel smplSizedModel(unsigned seed = 1) {
  const int num_vertices = 6890, num_joints = 24, num_shape = 10;
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::uniform_int_distribution<int> pick_joint(0, num_joints - 1);
  BodyModel model;
  model.parents = {-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21};
  for (int k = 0; k < num_joints; ++k) model.joint_names.push_back("joint_" + std::to_string(k));
  model.template_vertices = Points::NullaryExpr(num_vertices, 3, [&] { return uniform(random); });
  model.shape_directions =
      Eigen::MatrixXd::NullaryExpr(3 * num_vertices, num_shape, [&] { return 0.01 * uniform(random); });
  model.pose_directions = PoseDirections(Eigen::MatrixXf::NullaryExpr(
      3 * num_vertices, 9 * (num_joints - 1), [&] { return static_cast<float>(0.001 * uniform(random)); }));
  std::vector<Eigen::Triplet<double>> weights, regressor;
  for (int i = 0; i < num_vertices; ++i) {  // 4 bones per vertex, as SMPL's weights mostly have
    const int first = pick_joint(random);
    for (int b = 0; b < 4; ++b) weights.emplace_back(i, (first + 5 * b) % num_joints, 0.25);
  }
  for (int k = 0; k < num_joints; ++k) {
    for (int j = 0; j < 20; ++j) regressor.emplace_back(k, (k * 283 + j * 17) % num_vertices, 0.05);
  }
  model.skinning_weights.resize(num_vertices, num_joints);
  model.skinning_weights.setFromTriplets(weights.begin(), weights.end());
  model.joint_regressor.resize(num_joints, num_vertices);
  model.joint_regressor.setFromTriplets(regressor.begin(), regressor.end());
  model.faces.resize(0, 3);
  return model;
}

}  // namespace humanfit::bench
