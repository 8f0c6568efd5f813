#pragma once
// Private to humanfit_bodymodel: the kinematic tree and skinning weights of the body model
// from a MakeHuman rig (game_engine): the rig's root bone (`Root`) is dropped, its only
// child (`pelvis`) becomes joint 0 and receives Root's weights. buildRigSkeleton keeps a
// rig whole, its root as joint 0 (buildMakeHumanRigModel).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "humanfit/bodymodel/body_model.h"
#include "makehuman_assets.h"

namespace humanfit {
namespace makehuman {

struct Skeleton {
  // #J joint names = bone names, ordered depth first from the root with children sorted by
  // name, so parents come before children.
  std::vector<std::string> joint_names;
  std::vector<int> parents;  // parents[0] == -1
  // Per joint, the base-mesh vertices whose mean is its rest position (the bone head).
  std::vector<std::vector<int>> head_vertices;
  // Per joint, the rig's default head position (metres, humanfit frame).
  std::vector<Eigen::Vector3d> default_positions;
  // #V by #J (#V = the body vertices), rows summing to 1.
  SparseMatrixRowMajor skinning_weights;
};

// Inputs:
//   bones              the rig's bones (readRig)
//   weights            the rig's weights (readSkinningWeights), any vertex index
//   num_body_vertices  vertices kept (the skin, 0..num_body_vertices-1)
//   weights_path       named in errors
// Throws if the rig has not exactly one root with exactly one child, if a weight names an
// unknown bone, or if a body vertex has no weight. Weight sums off by rounding (the file's
// are within 1e-4 of 1) are renormalised per vertex.
Skeleton buildSkeleton(const std::vector<RigBone>& bones, const BoneWeights& weights, int num_body_vertices,
                       const std::string& weights_path);

// The same with every bone of the rig, its root bone as joint 0 (any number of children):
// #J = the number of bones. Throws, naming rig_path, if the rig has not exactly one root or
// some bones do not descend from it; and, naming weights_path, like buildSkeleton for the
// weights.
Skeleton buildRigSkeleton(const std::vector<RigBone>& bones, const BoneWeights& weights, int num_body_vertices,
                          const std::string& rig_path, const std::string& weights_path);

}  // namespace makehuman
}  // namespace humanfit
