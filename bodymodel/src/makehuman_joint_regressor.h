#pragma once
// Private to humanfit_bodymodel: the sparse joint regressor R (#J by #V, non-negative,
// rows summing to one) of the MakeHuman model, fitted on a population so that R V_s
// reproduces each body's rig joints (docs/ARCHITECTURE.md, "The body model").

#include <string>
#include <vector>

#include <Eigen/Core>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/makehuman_model.h"
#include "humanfit/core/progress.h"

namespace humanfit {
namespace makehuman {

// Solves  min_r 1/2 r^T G r - h^T r  subject to  r >= 0 and sum(r) = 1
// by the primal active-set method for convex QPs (Nocedal & Wright, Numerical
// Optimization, 2nd ed., Algorithm 16.3), which with the sum constraint kept in every
// equality-constrained subproblem is Lawson-Hanson NNLS made affine.
// Inputs:
//   gram   K by K symmetric positive semi-definite G
//   rhs    K vector h
//   start  index of the vertex e_start the iteration starts from (a feasible point)
// Output: K vector r, exactly feasible (renormalised to sum one).
Eigen::VectorXd solveNonNegativeAffineLeastSquares(const Eigen::MatrixXd& gram, const Eigen::VectorXd& rhs, int start);

struct JointRegressorOptions {
  // Candidate vertices of a joint: the skin vertices nearest to its mean position that
  // carry skinning weight of the joint's bone or its parent's (the root: its children's).
  int num_candidates = 128;
  // A joint not reproduced to `unstable_error` from those is refitted from this many
  // (the spine's cubes need skin from the front and the back of the torso).
  int wide_num_candidates = 512;
  // A joint whose cube is not reproduced from the skin to this mean error (training or
  // held-out, metres) is redefined as the centre of its skin ring (see the .cpp).
  double unstable_error = 0.008;
  // A vertex belongs to the skin ring of a joint if it has at least this weight for both
  // the joint's bone and its parent's.
  double ring_weight = 0.1;
  // Regressor weights below this are dropped (then the row is renormalised).
  double prune_weight = 1e-4;
};

struct JointRegressorFit {
  SparseMatrixRowMajor regressor;           // #J by #V
  std::vector<JointRegressorError> errors;  // per joint, on the held-out bodies
};

// Inputs:
//   training_bodies, held_out_bodies   N by 3#V and H by 3#V skin vertices (rows as in Population)
//   training_joints, held_out_joints   N by 3#J and H by 3#J rig joint positions (cube means)
//   skinning_weights                   #V by #J
//   parents, joint_names               #J each
// Output: the regressor and, per joint, its mean and max error on the held-out bodies
// against its target definition ("joint cube" or "skin ring").
JointRegressorFit fitJointRegressor(const Eigen::MatrixXf& training_bodies, const Eigen::MatrixXd& training_joints,
                                    const Eigen::MatrixXf& held_out_bodies, const Eigen::MatrixXd& held_out_joints,
                                    const SparseMatrixRowMajor& skinning_weights, const std::vector<int>& parents,
                                    const std::vector<std::string>& joint_names,
                                    const JointRegressorOptions& options = {}, const ProgressCallback& progress = {});

}  // namespace makehuman
}  // namespace humanfit
