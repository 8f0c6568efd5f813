#include "makehuman_skeleton.h"

#include <algorithm>
#include <functional>
#include <map>

#include "humanfit/core/error.h"

namespace humanfit {
namespace makehuman {

Skeleton buildSkeleton(const std::vector<RigBone>& bones, const BoneWeights& weights,
                       int num_body_vertices, const std::string& weights_path) {
  std::map<std::string, const RigBone*> by_name;
  std::map<std::string, std::vector<std::string>> children;
  std::vector<std::string> roots;
  for (const RigBone& bone : bones) {
    by_name[bone.name] = &bone;
    if (bone.parent.empty()) roots.push_back(bone.name);
  }
  for (const RigBone& bone : bones) {
    if (bone.parent.empty()) continue;
    if (by_name.count(bone.parent) == 0) {
      throw Error("rig bone '" + bone.name + "' has the unknown parent '" + bone.parent + "'");
    }
    children[bone.parent].push_back(bone.name);
  }
  for (auto& [parent, names] : children) std::sort(names.begin(), names.end());
  if (roots.size() != 1 || children[roots[0]].size() != 1) {
    throw Error("the rig must have one root bone with one child (game_engine: Root -> pelvis)");
  }
  const std::string dropped_root = roots[0];
  const std::string root = children[dropped_root][0];

  Skeleton skeleton;
  std::map<std::string, int> joint_of_bone;
  std::function<void(const std::string&, int)> visit = [&](const std::string& name, int parent) {
    const int joint = static_cast<int>(skeleton.joint_names.size());
    joint_of_bone[name] = joint;
    skeleton.joint_names.push_back(name);
    skeleton.parents.push_back(parent);
    skeleton.head_vertices.push_back(by_name[name]->head_vertices);
    skeleton.default_positions.push_back(by_name[name]->default_head_position);
    for (const std::string& child : children[name]) visit(child, joint);
  };
  visit(root, -1);
  joint_of_bone[dropped_root] = 0;  // the dropped root's weights go to the new root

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

}  // namespace makehuman
}  // namespace humanfit
