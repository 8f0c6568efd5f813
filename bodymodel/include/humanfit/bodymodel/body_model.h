#pragma once
// The data of a linear-blend-skinning body model in the SMPL formulation (Loper et al.
// 2015, SMPL: A Skinned Multi-Person Linear Model, eqs. 2-4; see docs/ARCHITECTURE.md):
//   shaped vertices  V_s = T + S b            (template T, shape directions S, betas b)
//   rest joints      J   = R V_s              (sparse joint regressor R)
//   pose features    f(p) = vec(R_k(p_k) - I) for every non-root joint k
//   posed rest mesh  V_p = V_s + P f(p)       (pose blend shapes P, optional)
//   posed vertex     v_i = sum_k W_ik A_k V_p,i, A_k = G_k translate(-J_k)
// The forward pass lives in forward.h; this header only holds the data.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>
#include <vector>

#include "humanfit/bodymodel/pose_directions.h"
#include "humanfit/core/mesh.h"

namespace humanfit {

using SparseMatrixRowMajor = Eigen::SparseMatrix<double, Eigen::RowMajor>;

struct BodyModel {
  // T: #V by 3 rest vertices at zero shape and zero pose, metres.
  Points template_vertices;
  // Mesh faces, #F by 3.
  Triangles faces;
  // S: 3#V by #K. Row 3*i+c is coordinate c of vertex i. Column k is shape direction k
  // already scaled by its standard deviation, so betas ~ N(0, I) (the SMPL convention).
  Eigen::MatrixXd shape_directions;
  // P: 3#V by 9(#J-1), or 3#V by 0 when the model has no pose blend shapes. Column
  // 9*(k-1) + 3*r + c multiplies entry (r, c) of (R_k - I) for joint k >= 1. Row 3*i+c
  // is coordinate c of vertex i. Single precision, tiled (pose_directions.h).
  PoseDirections pose_directions;
  // W: #V by #J skinning weights, non-negative, each row sums to 1.
  SparseMatrixRowMajor skinning_weights;
  // R: #J by #V joint regressor.
  SparseMatrixRowMajor joint_regressor;
  // parents[k] < k for k >= 1; parents[0] == -1 (joint 0 is the root).
  std::vector<int> parents;
  // One name per joint (e.g. "pelvis", "thigh_l").
  std::vector<std::string> joint_names;
  // Optional: mirror[i] is the left/right mirror vertex of vertex i (empty if unknown).
  std::vector<int> mirror;
  // Optional: standard deviation of each shape component in metres-norm units, i.e. the
  // norm of column k of S (empty if the file does not say).
  Eigen::VectorXd shape_standard_deviations;
  // Optional: fraction of the population's shape variance explained by each component.
  Eigen::VectorXd shape_explained_variance;

  int numVertices() const { return static_cast<int>(template_vertices.rows()); }
  int numFaces() const { return static_cast<int>(faces.rows()); }
  int numJoints() const { return static_cast<int>(parents.size()); }
  int numShapeComponents() const { return static_cast<int>(shape_directions.cols()); }
  bool hasPoseBlendShapes() const { return pose_directions.cols() > 0; }

  // Index of the joint of that name; throws humanfit::Error naming the known joints if
  // there is none.
  int jointIndex(const std::string& name) const;
};

// Checks every invariant listed above (sizes, parents before children, non-negative
// weights whose rows sum to one within tolerance, face indices in range, finite values)
// and throws humanfit::Error saying which array and which element is wrong. `source`
// (a file name) prefixes the message.
void validateBodyModel(const BodyModel& model, const std::string& source = "body model");

// The template as a triangle mesh (vertices and faces).
TriangleMesh templateMesh(const BodyModel& model);

// A finger or thumb joint of the default rig: the name starts with thumb_, index_, middle_,
// ring_ or pinky_.
bool isFingerJoint(const std::string& joint_name);

// #V: the joint with each vertex's largest skinning weight (the part of the body it moves
// with), -1 for a vertex without weights.
std::vector<int> dominantJoints(const BodyModel& model);

// Where the default model is looked for, in order (the names of the files, whether they
// exist or not):
//  1. beside the running program, as an installed program finds it: <program folder>/
//     ../share/humanfit/humanfit-default.npz for a program in <prefix>/bin (the humanfit
//     CLI after `cmake --install`, wherever the prefix is);
//  2. the model the build wrote into its build tree, <build>/models/humanfit-default.npz;
//  3. the install prefix the build was configured with, <CMAKE_INSTALL_PREFIX>/share/
//     humanfit/humanfit-default.npz (a program elsewhere, linked against the libraries
//     installed there).
std::vector<std::string> defaultModelLocations();

// Path of the default model: $HUMANFIT_MODEL if set (not checked to exist), else the first
// of defaultModelLocations() that exists. Throws humanfit::Error listing the locations and
// how to build or name a model if none does.
std::string defaultModelPath();

// `path` itself when not empty; else defaultModelPath(), checked to exist (throws
// humanfit::Error saying how to build or name a model otherwise). What every command
// taking an optional MODEL uses.
std::string modelPathOrDefault(const std::string& path);

}  // namespace humanfit
