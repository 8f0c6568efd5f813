#include "makehuman_skeleton.h"

#include <algorithm>
#include <functional>
#include <map>

#include "humanfit/core/error.h"

namespace humanfit {
namespace makehuman {

namespace {

// The rig's bones by name, each bone's children sorted by name, and the root bones.
struct BoneTree {
  std::map<std::string, const RigBone*> by_name;
  std::map<std::string, std::vector<std::string>> children;
  std::vector<std::string> roots;
};

// `rig_path` (if not empty) prefixes the error about an unknown parent.
BoneTree boneTree(const std::vector<RigBone>& bones, const std::string& rig_path) {
  BoneTree tree;
  for (const RigBone& bone : bones) {
    tree.by_name[bone.name] = &bone;
    if (bone.parent.empty()) tree.roots.push_back(bone.name);
  }
  for (const RigBone& bone : bones) {
    if (bone.parent.empty()) continue;
    if (tree.by_name.count(bone.parent) == 0) {
      const std::string where = rig_path.empty() ? std::string() : "'" + rig_path + "': ";
      throw Error(where + "rig bone '" + bone.name + "' has the unknown parent '" + bone.parent + "'");
    }
    tree.children[bone.parent].push_back(bone.name);
  }
  for (auto& [parent, names] : tree.children) std::sort(names.begin(), names.end());
  return tree;
}

// The joints of the subtree of bone `root`, depth first (children by name), and the skinning
// weights of their bones; the weights of bone `merged_into_root` (if not empty) go to the
// root joint.
Skeleton assembleSkeleton(BoneTree& tree, const std::string& root, const std::string& merged_into_root,
                          const BoneWeights& weights, int num_body_vertices, const std::string& weights_path) {
  Skeleton skeleton;
  std::map<std::string, int> joint_of_bone;
  std::function<void(const std::string&, int)> visit = [&](const std::string& name, int parent) {
    const int joint = static_cast<int>(skeleton.joint_names.size());
    joint_of_bone[name] = joint;
    skeleton.joint_names.push_back(name);
    skeleton.parents.push_back(parent);
    skeleton.head_vertices.push_back(tree.by_name[name]->head_vertices);
    skeleton.default_positions.push_back(tree.by_name[name]->default_head_position);
    for (const std::string& child : tree.children[name]) visit(child, joint);
  };
  visit(root, -1);
  if (!merged_into_root.empty()) joint_of_bone[merged_into_root] = 0;

  // Sum duplicate (vertex, joint) entries, then normalise each vertex.
  std::vector<std::map<int, double>> vertex_weights(num_body_vertices);
  for (const auto& [bone, entries] : weights) {
    const auto joint = joint_of_bone.find(bone);
    if (joint == joint_of_bone.end()) {
      throw Error("'" + weights_path + "': weights of the unknown bone '" + bone + "'");
    }
    for (const auto& [vertex, weight] : entries) {
      if (vertex < num_body_vertices && weight > 0.0) vertex_weights[vertex][joint->second] += weight;
    }
  }
  std::vector<Eigen::Triplet<double>> triplets;
  for (int vertex = 0; vertex < num_body_vertices; ++vertex) {
    double sum = 0;
    for (const auto& [joint, weight] : vertex_weights[vertex]) sum += weight;
    if (!(sum > 0.0)) {
      throw Error("'" + weights_path + "': body vertex " + std::to_string(vertex) + " has no skinning weight");
    }
    for (const auto& [joint, weight] : vertex_weights[vertex]) triplets.emplace_back(vertex, joint, weight / sum);
  }
  const int num_joints = static_cast<int>(skeleton.joint_names.size());
  skeleton.skinning_weights.resize(num_body_vertices, num_joints);
  skeleton.skinning_weights.setFromTriplets(triplets.begin(), triplets.end());
  return skeleton;
}

}  // namespace

Skeleton buildSkeleton(const std::vector<RigBone>& bones, const BoneWeights& weights, int num_body_vertices,
                       const std::string& weights_path) {
  BoneTree tree = boneTree(bones, "");
  if (tree.roots.size() != 1 || tree.children[tree.roots[0]].size() != 1) {
    throw Error("the rig must have one root bone with one child (game_engine: Root -> pelvis)");
  }
  const std::string dropped_root = tree.roots[0];
  const std::string root = tree.children[dropped_root][0];
  return assembleSkeleton(tree, root, dropped_root, weights, num_body_vertices, weights_path);
}

Skeleton buildRigSkeleton(const std::vector<RigBone>& bones, const BoneWeights& weights, int num_body_vertices,
                          const std::string& rig_path, const std::string& weights_path) {
  BoneTree tree = boneTree(bones, rig_path);
  if (tree.roots.size() != 1) {
    throw Error("'" + rig_path + "': the rig must have one root bone, it has " + std::to_string(tree.roots.size()));
  }
  std::size_t reached = 0;
  for (std::vector<std::string> stack = {tree.roots[0]}; !stack.empty();) {
    const std::string bone = stack.back();
    stack.pop_back();
    ++reached;
    stack.insert(stack.end(), tree.children[bone].begin(), tree.children[bone].end());
  }
  if (reached != bones.size()) {
    throw Error("'" + rig_path + "': " + std::to_string(bones.size() - reached) +
                " rig bones do not descend from the root bone '" + tree.roots[0] + "' (a cycle of parents)");
  }
  return assembleSkeleton(tree, tree.roots[0], "", weights, num_body_vertices, weights_path);
}

}  // namespace makehuman
}  // namespace humanfit
