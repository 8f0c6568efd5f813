#include "hand_regions.h"

#include <algorithm>

namespace humanfit {
namespace {

bool hasPrefix(const std::string& name, const std::vector<std::string>& prefixes) {
  for (const std::string& prefix : prefixes) {
    if (name.rfind(prefix, 0) == 0) return true;
  }
  return false;
}

constexpr double kResolvedRadius = 0.01;  // metres: scan points counted as seeing a hand
constexpr double kReach = 0.03;           // metres: scan points the stage pairs with a hand

}  // namespace

HandRegions::HandRegions(const BodyModel& model, const std::vector<std::string>& stiff_prefixes)
    : hand_of_joint(model.numJoints(), -1) {
  for (int k = 1; k < model.numJoints(); ++k) {
    if (!hasPrefix(model.joint_names[k], stiff_prefixes)) continue;
    int hand = k;
    while (hand > 0 && hasPrefix(model.joint_names[hand], stiff_prefixes)) hand = model.parents[hand];
    if (hand <= 0) continue;  // stiff joints hanging from the root belong to no hand
    hand_of_joint[k] = hand;
    hand_of_joint[hand] = hand;
  }
  for (int k = 0; k < model.numJoints(); ++k) {
    if (hand_of_joint[k] == k) hands.push_back(k);
  }
  const std::vector<int> dominant = dominantJoints(model);
  hand_of_vertex.resize(dominant.size());
  for (std::size_t v = 0; v < dominant.size(); ++v)
    hand_of_vertex[v] = dominant[v] >= 0 ? hand_of_joint[dominant[v]] : -1;
}

ResolvedHands resolvedHands(const BodyModel& model, const HandRegions& regions, const Points& vertices,
                            const KdTree& scan_tree, int min_points, int max_points_per_hand) {
  ResolvedHands resolved;
  resolved.free_joint.assign(model.numJoints(), 0);
  std::vector<int> hand_vertices;
  for (int v = 0; v < model.numVertices(); ++v) {
    if (regions.hand_of_vertex[v] >= 0) hand_vertices.push_back(v);
  }
  if (hand_vertices.empty()) {
    resolved.detail = "the model has no hands with stiff joints";
    return resolved;
  }
  Points hand_points(static_cast<Eigen::Index>(hand_vertices.size()), 3);
  for (std::size_t n = 0; n < hand_vertices.size(); ++n) hand_points.row(n) = vertices.row(hand_vertices[n]);
  const KdTree hand_tree(hand_points);
  Eigen::VectorXd squared;
  const Eigen::VectorXi nearest = hand_tree.nearestIndices(scan_tree.points(), &squared);

  std::vector<int> seen(model.numJoints(), 0);
  for (Eigen::Index i = 0; i < nearest.size(); ++i) {
    if (squared[i] <= kResolvedRadius * kResolvedRadius) ++seen[regions.hand_of_vertex[hand_vertices[nearest[i]]]];
  }
  for (int hand : regions.hands) {
    const bool fitted = seen[hand] >= min_points;
    if (!resolved.detail.empty()) resolved.detail += "; ";
    resolved.detail += model.joint_names[hand] + (fitted ? " fitted (" : " held (") + std::to_string(seen[hand]) +
                       " scan points within 1 cm" + (fitted ? ")" : ", fewer than " + std::to_string(min_points) + ")");
    if (!fitted) continue;
    for (int k = 0; k < model.numJoints(); ++k) {
      if (regions.hand_of_joint[k] == hand) resolved.free_joint[k] = 1;
    }
  }
  for (int v : hand_vertices) {
    if (resolved.free_joint[regions.hand_of_vertex[v]]) resolved.vertices.push_back(v);
  }
  std::vector<std::vector<Eigen::Index>> reached(model.numJoints());  // per hand joint
  for (Eigen::Index i = 0; i < nearest.size(); ++i) {
    const int hand = regions.hand_of_vertex[hand_vertices[nearest[i]]];
    if (squared[i] <= kReach * kReach && resolved.free_joint[hand]) reached[hand].push_back(i);
  }
  for (int hand : regions.hands) {
    const std::vector<Eigen::Index>& rows = reached[hand];
    const std::size_t used =
        max_points_per_hand > 0 ? std::min<std::size_t>(rows.size(), max_points_per_hand) : rows.size();
    for (std::size_t k = 0; k < used; ++k) resolved.scan_rows.push_back(rows[k * rows.size() / used]);
    if (used < rows.size()) {
      resolved.detail += "; " + model.joint_names[hand] + ": " + std::to_string(used) + " of its " +
                         std::to_string(rows.size()) + " scan points within 3 cm used";
    }
  }
  std::sort(resolved.scan_rows.begin(), resolved.scan_rows.end());
  return resolved;
}

}  // namespace humanfit
