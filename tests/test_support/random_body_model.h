#pragma once
// Small random but valid body models for the model-file and CLI tests.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <random>
#include <string>
#include <vector>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/core/mesh.h"

namespace humanfit::testing {

// A random but valid model: `parents` fixes the joint count, rows of the weights and
// the regressor are random non-negative and sum to one, with some exact zeros.
inline BodyModel randomModel(const std::vector<int>& parents, int num_vertices = 50, int num_shapes = 3,
                             bool pose_blend_shapes = true, unsigned seed = 7) {
  std::mt19937 generator(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 0.01);
  const int num_joints = static_cast<int>(parents.size());
  BodyModel model;
  model.template_vertices = Points(num_vertices, 3);
  for (int i = 0; i < model.template_vertices.size(); ++i) model.template_vertices.data()[i] = uniform(generator) - 0.5;
  model.faces = Triangles(2 * num_vertices, 3);
  for (int i = 0; i < model.faces.size(); ++i) model.faces.data()[i] = static_cast<int>(generator() % num_vertices);
  model.shape_directions = Eigen::MatrixXd(3 * num_vertices, num_shapes);
  for (int i = 0; i < model.shape_directions.size(); ++i) model.shape_directions.data()[i] = normal(generator);
  model.pose_directions =
      PoseDirections(Eigen::MatrixXf::NullaryExpr(3 * num_vertices, pose_blend_shapes ? 9 * (num_joints - 1) : 0,
                                                  [&] { return static_cast<float>(normal(generator)); }));

  auto randomRows = [&](int rows, int columns, double zero_fraction) {
    Eigen::MatrixXd dense(rows, columns);
    for (int row = 0; row < rows; ++row) {
      for (int column = 0; column < columns; ++column) {
        dense(row, column) = uniform(generator) < zero_fraction ? 0.0 : uniform(generator);
      }
      dense(row, generator() % columns) += 0.5;  // never an all-zero row
      dense.row(row) /= dense.row(row).sum();
    }
    return SparseMatrixRowMajor(dense.sparseView());
  };
  model.skinning_weights = randomRows(num_vertices, num_joints, 0.5);
  model.joint_regressor = randomRows(num_joints, num_vertices, 0.8);
  model.parents = parents;
  for (int joint = 0; joint < num_joints; ++joint) model.joint_names.push_back("joint_" + std::to_string(joint));
  if (num_joints > 1) model.joint_names[1] = "th\xc3\xafgh_l";  // non-ASCII survives
  for (int i = 0; i < num_vertices; ++i) model.mirror.push_back(num_vertices - 1 - i);
  model.shape_standard_deviations = Eigen::VectorXd::NullaryExpr(num_shapes, [&] { return uniform(generator); });
  model.shape_explained_variance = Eigen::VectorXd::NullaryExpr(num_shapes, [&] { return uniform(generator); });
  return model;
}

}  // namespace humanfit::testing
