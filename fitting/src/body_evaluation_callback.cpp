// Analytic LBS derivatives of the posed vertices; the formulas are in the header.
#include "humanfit/fitting/internal/body_evaluation_callback.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "humanfit/core/error.h"
#include "humanfit/core/parallel_for.h"

namespace humanfit {
namespace {

Eigen::Matrix3d crossMatrix(const Eigen::Vector3d& w) {
  Eigen::Matrix3d k;
  k << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return k;
}

// Left Jacobian of SO(3): d exp([p + e]_x) / de = [Jl(p) e]_x exp([p]_x)
// (Barfoot, State Estimation for Robotics, eq. 7.77a).
Eigen::Matrix3d leftJacobian(const Eigen::Vector3d& p) {
  const double squared_angle = p.squaredNorm();
  const Eigen::Matrix3d k = crossMatrix(p);
  if (squared_angle < 1e-8) return Eigen::Matrix3d::Identity() + 0.5 * k + k * k / 6.0;
  const double angle = std::sqrt(squared_angle);
  return Eigen::Matrix3d::Identity() + (1.0 - std::cos(angle)) / squared_angle * k +
         (angle - std::sin(angle)) / (squared_angle * angle) * k * k;
}

}  // namespace

BodyParameterBlocks BodyParameterBlocks::fromParameters(const BodyModel& model, const BodyParameters& parameters,
                                                        int num_shape) {
  if (parameters.pose.size() != 3 * model.numJoints()) {
    throw Error("body parameters: the pose has " + std::to_string(parameters.pose.size()) +
                " values but the model has " + std::to_string(model.numJoints()) + " joints (expected " +
                std::to_string(3 * model.numJoints()) + " axis-angle values)");
  }
  BodyParameterBlocks blocks;
  blocks.pose = parameters.pose;
  blocks.shape = Eigen::VectorXd::Zero(num_shape);
  const int copied = std::min<int>(num_shape, static_cast<int>(parameters.shape.size()));
  blocks.shape.head(copied) = parameters.shape.head(copied);
  blocks.translation = parameters.translation;
  blocks.scale = parameters.scale;
  return blocks;
}

BodyParameters BodyParameterBlocks::toParameters() const {
  BodyParameters parameters;
  parameters.shape = shape;
  parameters.pose = pose;
  parameters.translation = translation;
  parameters.scale = scale;
  return parameters;
}

BodyEvaluationCallback::BodyEvaluationCallback(const BodyModel& model, BodyParameterBlocks& blocks, int num_threads)
    : model_(model), blocks_(blocks), num_threads_(num_threads) {
  const int num_vertices = model.numVertices();
  const int num_joints = model.numJoints();
  const int num_shape = numShape();
  if (num_shape > model.numShapeComponents()) {
    throw Error("fitter: " + std::to_string(num_shape) + " shape coefficients requested but the model has " +
                std::to_string(model.numShapeComponents()));
  }
  // Influencing joints: ancestors-or-self of every joint with a skinning weight.
  offsets_.assign(num_vertices + 1, 0);
  std::vector<char> marked(num_joints, 0);
  for (int i = 0; i < num_vertices; ++i) {
    std::fill(marked.begin(), marked.end(), 0);
    for (SparseMatrixRowMajor::InnerIterator it(model.skinning_weights, i); it; ++it) {
      if (it.value() == 0.0) continue;
      for (int j = static_cast<int>(it.col()); j >= 0 && !marked[j]; j = model.parents[j]) marked[j] = 1;
    }
    for (int j = 0; j < num_joints; ++j) {
      if (marked[j]) joints_of_vertex_.push_back(j);
    }
    offsets_[i + 1] = static_cast<int>(joints_of_vertex_.size());
  }
  // dJ/db = R S (constant).
  joint_shape_directions_ = Eigen::MatrixXd::Zero(3 * num_joints, num_shape);
  for (int k = 0; k < num_joints; ++k) {
    for (SparseMatrixRowMajor::InnerIterator it(model.joint_regressor, k); it; ++it) {
      for (int c = 0; c < 3; ++c) {
        joint_shape_directions_.row(3 * k + c) +=
            it.value() * model.shape_directions.row(3 * it.col() + c).head(num_shape);
      }
    }
  }
  pose_jacobians_.assign(9 * joints_of_vertex_.size(), 0.0);
  shape_jacobians_.assign(3 * static_cast<size_t>(num_shape) * num_vertices, 0.0);
  scale_jacobians_.assign(3 * static_cast<size_t>(num_vertices), 0.0);
  jacobian_vertices_.resize(num_vertices);
  for (int i = 0; i < num_vertices; ++i) jacobian_vertices_[i] = i;
}

void BodyEvaluationCallback::setJacobianVertices(const std::vector<int>& vertices) {
  for (int v : vertices) {
    if (v < 0 || v >= model_.numVertices()) {
      throw Error("fitter: vertex " + std::to_string(v) + " is out of range (the model has " +
                  std::to_string(model_.numVertices()) + " vertices)");
    }
  }
  jacobian_vertices_ = vertices;
}

void BodyEvaluationCallback::PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) {
  if (new_evaluation_point || evaluate_jacobians) evaluate(evaluate_jacobians);
}

void BodyEvaluationCallback::evaluate(bool evaluate_jacobians) {
  ForwardOptions options;
  options.use_pose_blend_shapes = false;
  evaluateBody<double>(model_, blocks_.shape.data(), numShape(), blocks_.pose.data(), blocks_.translation.data(),
                       blocks_.scale, state_, options);
  if (evaluate_jacobians) computeJacobians();
}

void BodyEvaluationCallback::computeJacobians() {
  const int num_joints = model_.numJoints();
  const int num_shape = numShape();
  const double scale = blocks_.scale;
  // Per joint: world angular velocities Omega_j and the shape terms D_k.
  std::vector<Eigen::Matrix3d> angular(num_joints);
  std::vector<Eigen::MatrixXd> joint_position_shape(num_joints);  // dg_k/db, 3 by K
  std::vector<Eigen::MatrixXd> shape_offsets(num_joints);         // D_k, 3 by K
  for (int k = 0; k < num_joints; ++k) {
    const int parent = model_.parents[k];
    const Eigen::Vector3d local(blocks_.pose.data() + 3 * k);
    const Eigen::Matrix3d parent_rotation =
        parent < 0 ? Eigen::Matrix3d::Identity() : Eigen::Matrix3d(state_.joint_transforms[parent].leftCols<3>());
    angular[k] = parent_rotation * leftJacobian(local);
    const Eigen::MatrixXd joint_shape = joint_shape_directions_.middleRows(3 * k, 3);
    if (parent < 0) {
      joint_position_shape[k] = joint_shape;
    } else {
      joint_position_shape[k] = joint_position_shape[parent] +
                                parent_rotation * (joint_shape - joint_shape_directions_.middleRows(3 * parent, 3));
    }
    shape_offsets[k] = joint_position_shape[k] - state_.joint_transforms[k].leftCols<3>() * joint_shape;
  }

  const int count = static_cast<int>(jacobian_vertices_.size());
  parallelFor(
      count, 256,
      [&](int begin, int end) {
        std::vector<Eigen::Vector3d> lever(num_joints);  // r_ij, indexed by joint
        Eigen::MatrixXd shape_jacobian(3, num_shape);
        for (int n = begin; n < end; ++n) {
          const int i = jacobian_vertices_[n];
          const int* joints = influencingJoints(i);
          const int num_influencing = numInfluencingJoints(i);
          for (int s = 0; s < num_influencing; ++s) lever[joints[s]].setZero();
          const Eigen::Vector3d rest = state_.shaped_vertices.row(i).transpose();
          Eigen::Vector3d unscaled = Eigen::Vector3d::Zero();
          Eigen::Matrix3d blended_rotation = Eigen::Matrix3d::Zero();
          shape_jacobian.setZero();
          for (SparseMatrixRowMajor::InnerIterator it(model_.skinning_weights, i); it; ++it) {
            const double weight = it.value();
            if (weight == 0.0) continue;
            const int k = static_cast<int>(it.col());
            const RigidTransformOf<double>& skinning = state_.skinning_transforms[k];
            const Eigen::Vector3d attached = skinning.leftCols<3>() * rest + skinning.col(3);  // x_ik
            unscaled += weight * attached;
            blended_rotation += weight * skinning.leftCols<3>();
            if (num_shape > 0) shape_jacobian += weight * shape_offsets[k];
            for (int j = k; j >= 0; j = model_.parents[j]) {
              lever[j] += weight * (attached - state_.joint_transforms[j].col(3));
            }
          }
          for (int s = 0; s < num_influencing; ++s) {
            Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> block(pose_jacobians_.data() +
                                                                           9 * (offsets_[i] + s));
            block = -scale * crossMatrix(lever[joints[s]]) * angular[joints[s]];
          }
          if (num_shape > 0) {
            for (int c = 0; c < 3; ++c) {
              shape_jacobian.row(c) +=
                  blended_rotation.row(c) * model_.shape_directions.middleRows(3 * i, 3).leftCols(num_shape);
            }
            Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>>(
                shape_jacobians_.data() + 3 * num_shape * i, 3, num_shape) = scale * shape_jacobian;
          }
          Eigen::Map<Eigen::Vector3d>(scale_jacobians_.data() + 3 * i) = unscaled;
        }
      },
      num_threads_);
}

}  // namespace humanfit
