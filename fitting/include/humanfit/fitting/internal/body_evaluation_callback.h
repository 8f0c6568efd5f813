#pragma once
// Internal: the fitter's Ceres plumbing, not part of humanfit's API (docs/library.md).
//
// The body model evaluated once per Ceres evaluation (docs/ARCHITECTURE.md, "Fitting with Ceres"):
// a ceres::EvaluationCallback that computes the posed vertices and, when Ceres asks for
// Jacobians, the analytic derivatives of the vertices that correspondences use, which the
// correspondence costs (correspondence_costs.h) then only read.
//
// Parameter blocks (BodyParameterBlocks): one axis-angle 3-vector per joint (joint 0 is
// the global rotation about the root joint), the first num_shape betas, the translation
// and the global scale. Linear blend skinning without pose blend shapes:
//   u_i = sum_k W_ik x_ik,  x_ik = A_k [V_s,i; 1],  v_i = s u_i + t.
// Derivatives (G_j = [R_j | g_j] the world transform of joint j, p_j its local axis-angle):
//   pose   rotating joint j by p_j moves every frame k below it (k = j included) about
//          g_j with the world angular velocity Omega_j = R_parent(j) Jl(p_j) (Jl the left
//          Jacobian of SO(3)), so dv_i/dp_j = -s [r_ij]_x Omega_j with
//          r_ij = sum over the joints k influencing i with j an ancestor-or-self of k of
//          W_ik (x_ik - g_j)
//   shape  dv_i/db = s (sum_k W_ik (R_k S_i + D_k)), D_k = dg_k/db - R_k dJ_k/db,
//          dg_k/db = dg_parent/db + R_parent (dJ_k/db - dJ_parent/db), dJ/db = R S
//   translation  I;  scale  u_i.
// The Jets of evaluateBody<T> (forward.h) are the reference these are tested against.
//
// Pose blend shapes are not used: the fitter evaluates every model without them.

#include <ceres/evaluation_callback.h>

#include <Eigen/Core>
#include <vector>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/forward.h"

namespace humanfit {

// The optimised values, in memory Ceres can point at (one block per joint in pose).
struct BodyParameterBlocks {
  Eigen::VectorXd pose;   // 3#J: block k is pose.data() + 3k
  Eigen::VectorXd shape;  // num_shape betas (may be empty)
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.0;

  // num_shape betas taken from parameters.shape (zero-padded or truncated).
  // Throws humanfit::Error if the pose does not have 3#J values.
  static BodyParameterBlocks fromParameters(const BodyModel& model, const BodyParameters& parameters, int num_shape);
  BodyParameters toParameters() const;
  double* jointBlock(int joint) { return pose.data() + 3 * joint; }
};

class BodyEvaluationCallback : public ceres::EvaluationCallback {
 public:
  // The model and blocks must outlive the callback. Throws humanfit::Error if
  // blocks.shape has more betas than the model has shape components. The Jacobians are
  // computed on up to num_threads threads (0: every core).
  BodyEvaluationCallback(const BodyModel& model, BodyParameterBlocks& blocks, int num_threads = 0);

  // Vertices whose Jacobians are computed (those correspondences read); others keep stale
  // Jacobians. Indices in [0, #V) (checked).
  void setJacobianVertices(const std::vector<int>& vertices);

  // Ceres' hook: evaluates the model at the values now in the blocks; Jacobians too if
  // evaluate_jacobians.
  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override;
  // The same, callable directly.
  void evaluate(bool evaluate_jacobians);

  const BodyModel& model() const { return model_; }
  int numShape() const { return static_cast<int>(blocks_.shape.size()); }
  // #V by 3 posed vertices at the last evaluation.
  const Points& vertices() const { return state_.vertices; }
  // #J by 3 posed joints at the last evaluation.
  const Points& joints() const { return state_.posed_joints; }

  // The joints whose rotation moves vertex i (ancestors-or-self of its skinning joints),
  // ascending: influencingJoints(i)[0 .. numInfluencingJoints(i)).
  int numInfluencingJoints(int vertex) const { return offsets_[vertex + 1] - offsets_[vertex]; }
  const int* influencingJoints(int vertex) const { return joints_of_vertex_.data() + offsets_[vertex]; }
  // dv_i / dp_j for j = influencingJoints(i)[slot]: 3 by 3, row-major.
  const double* poseJacobian(int vertex, int slot) const {
    return pose_jacobians_.data() + 9 * (offsets_[vertex] + slot);
  }
  // dv_i / db: 3 by num_shape, row-major.
  const double* shapeJacobian(int vertex) const { return shape_jacobians_.data() + 3 * numShape() * vertex; }
  // dv_i / ds: 3 values (the unscaled posed vertex u_i).
  const double* scaleJacobian(int vertex) const { return scale_jacobians_.data() + 3 * vertex; }

 private:
  void computeJacobians();

  const BodyModel& model_;
  BodyParameterBlocks& blocks_;
  BodyState<double> state_;
  std::vector<int> offsets_;                // #V + 1, CSR over joints_of_vertex_
  std::vector<int> joints_of_vertex_;       // influencing joints per vertex, ascending
  Eigen::MatrixXd joint_shape_directions_;  // 3#J by num_shape: dJ/db = R S
  std::vector<int> jacobian_vertices_;
  std::vector<double> pose_jacobians_;   // 9 per (vertex, influencing joint)
  std::vector<double> shape_jacobians_;  // 3 num_shape per vertex
  std::vector<double> scale_jacobians_;  // 3 per vertex
  int num_threads_;
};

}  // namespace humanfit
