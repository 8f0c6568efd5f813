#pragma once
// The forward pass of the body model (SMPL paper, eqs. 2-4; docs/ARCHITECTURE.md, "The body
// model"), templated on the scalar so that ceres::Jet flows through it:
//   V_s = T + S b,  J = R V_s,  V_p = V_s + P f(p),
//   G_0 = [R(p_0) | J_0],  G_k = G_parent(k) [R(p_k) | J_k - J_parent(k)],
//   A_k = G_k translate(-J_k),  v_i = scale * sum_k W_ik A_k V_p,i + translation.
// Pose is one axis-angle 3-vector per joint, relative to the parent, in the rest pose's
// world-aligned frames; pose zero is the template's own rest pose.

#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/internal/forward_kernels.h"
#include "humanfit/bodymodel/rotation.h"
#include "humanfit/core/error.h"

namespace humanfit {

template <typename T>
using PointsOf = Eigen::Matrix<T, Eigen::Dynamic, 3, Eigen::RowMajor>;
template <typename T>
using RigidTransformOf = Eigen::Matrix<T, 3, 4>;  // [rotation | translation]

struct ForwardOptions {
  // Apply the model's pose blend shapes P f(p) when it has them; false skips them (faster,
  // and what SMPL-style fits often do in early stages).
  bool use_pose_blend_shapes = true;
  // Compute posed vertices; false stops after the joints (for joint-only energies).
  bool compute_vertices = true;
};

// Everything the forward pass computes. Sizes: #V vertices, #J joints.
template <typename T>
struct BodyState {
  PointsOf<T> shaped_vertices;                           // #V by 3: V_s = T + S b (rest pose, no scale/translation)
  PointsOf<T> rest_joints;                               // #J by 3: J = R V_s
  std::vector<RigidTransformOf<T>> joint_transforms;     // #J: G_k (world, before scale/translation)
  std::vector<RigidTransformOf<T>> skinning_transforms;  // #J: A_k = G_k translate(-J_k)
  PointsOf<T> posed_joints;                              // #J by 3: scale * (translation part of G_k) + translation
  PointsOf<T> vertices;                                  // #V by 3: posed vertices (empty if !compute_vertices)
};

// Evaluates the model. shape: num_shape betas (num_shape <= #K; the rest are zero);
// pose: 3#J axis-angle values; translation: 3 values; scale: global scale about the origin.
template <typename T>
void evaluateBody(const BodyModel& model, const T* shape, int num_shape, const T* pose, const T* translation,
                  const T& scale, BodyState<T>& state, const ForwardOptions& options = {});

// Plain double parameters for callers that do not need derivatives.
struct BodyParameters {
  Eigen::VectorXd shape;  // betas; may be shorter than the model's #K (rest are zero)
  Eigen::VectorXd pose;   // 3#J axis-angle values
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.0;

  // Zero shape, zero pose, no translation, scale 1: the template itself.
  static BodyParameters restPose(const BodyModel& model);
};

BodyState<double> evaluateBody(const BodyModel& model, const BodyParameters& parameters,
                               const ForwardOptions& options = {});

// The posed body as a triangle mesh with the model's faces.
TriangleMesh posedMesh(const BodyModel& model, const BodyParameters& parameters, const ForwardOptions& options = {});

// ---------------------------------------------------------------------------------------
// Implementation.

template <typename T>
void evaluateBody(const BodyModel& model, const T* shape, int num_shape, const T* pose, const T* translation,
                  const T& scale, BodyState<T>& state, const ForwardOptions& options) {
  const int num_vertices = model.numVertices();
  const int num_joints = model.numJoints();
  if (num_shape < 0 || num_shape > model.numShapeComponents()) {
    throw Error("evaluateBody: " + std::to_string(num_shape) + " shape coefficients given but the model has " +
                std::to_string(model.numShapeComponents()));
  }

  // V_s = T + S b
  state.shaped_vertices = model.template_vertices.template cast<T>();
  forward_detail::addLinearCombination(model.shape_directions, shape, num_shape, state.shaped_vertices.data());

  // J = R V_s
  state.rest_joints.setZero(num_joints, 3);
  for (int j = 0; j < num_joints; ++j) {
    for (SparseMatrixRowMajor::InnerIterator it(model.joint_regressor, j); it; ++it) {
      state.rest_joints.row(j) += it.value() * state.shaped_vertices.row(it.col());
    }
  }

  // Local rotations, world transforms G_k and skinning transforms A_k = [R^w_k | t_k].
  // t_k = G_k.t - R^w_k J_k is computed by the equivalent recursion
  // t_k = t_parent + (R^w_parent - R^w_k) J_k (t_root = (I - R^w_0) J_0), which is exactly
  // zero in the rest pose, so pose zero reproduces the shaped mesh bit for bit.
  std::vector<Eigen::Matrix<T, 3, 3>> local_rotations(num_joints);
  state.joint_transforms.resize(num_joints);
  state.skinning_transforms.resize(num_joints);
  for (int k = 0; k < num_joints; ++k) {
    local_rotations[k] = axisAngleToRotation(pose + 3 * k);
    const int parent = model.parents[k];
    const Eigen::Matrix<T, 3, 1> joint = state.rest_joints.row(k).transpose();
    RigidTransformOf<T>& skinning = state.skinning_transforms[k];
    if (parent < 0) {
      skinning.template leftCols<3>() = local_rotations[k];
      skinning.col(3) = joint - local_rotations[k] * joint;
    } else {
      const RigidTransformOf<T>& parent_skinning = state.skinning_transforms[parent];
      skinning.template leftCols<3>() = parent_skinning.template leftCols<3>() * local_rotations[k];
      skinning.col(3) =
          parent_skinning.col(3) + (parent_skinning.template leftCols<3>() - skinning.template leftCols<3>()) * joint;
    }
    RigidTransformOf<T>& world = state.joint_transforms[k];
    world.template leftCols<3>() = skinning.template leftCols<3>();
    world.col(3) = skinning.col(3) + skinning.template leftCols<3>() * joint;
  }

  const Eigen::Matrix<T, 3, 1> global_translation(translation[0], translation[1], translation[2]);
  state.posed_joints.resize(num_joints, 3);
  for (int k = 0; k < num_joints; ++k) {
    state.posed_joints.row(k) = (scale * state.joint_transforms[k].col(3) + global_translation).transpose();
  }
  if (!options.compute_vertices) {
    state.vertices.resize(0, 3);
    return;
  }

  // V_p = V_s + P f(p), f = entries of (R_k - I) for k >= 1, row-major per joint.
  PointsOf<T> pose_shaped = state.shaped_vertices;
  if (options.use_pose_blend_shapes && model.hasPoseBlendShapes()) {
    std::vector<T> features(9 * (num_joints - 1));
    for (int k = 1; k < num_joints; ++k) {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
          features[9 * (k - 1) + 3 * r + c] = local_rotations[k](r, c) - T(r == c ? 1 : 0);
        }
      }
    }
    model.pose_directions.addProductTo(features.data(), pose_shaped.data());
  }

  // v_i = scale * sum_k W_ik A_k [V_p,i; 1] + translation (see skinVertices).
  std::vector<T> displacements(12 * static_cast<std::size_t>(num_joints));  // row-major 3x4 each
  for (int k = 0; k < num_joints; ++k) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        displacements[12 * k + 4 * r + c] = state.skinning_transforms[k](r, c) - T(r == c ? 1 : 0);
      }
    }
  }
  state.vertices.resize(num_vertices, 3);
  forward_detail::skinVertices(model.skinning_weights, displacements.data(), pose_shaped.data(), scale, translation,
                               state.vertices.data());
}

}  // namespace humanfit
