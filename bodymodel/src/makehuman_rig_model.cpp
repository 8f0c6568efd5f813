// buildMakeHumanRigModel: one MakeHuman rig, whole, on the base mesh (makehuman_model.h).

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "humanfit/bodymodel/makehuman_model.h"
#include "humanfit/core/error.h"
#include "makehuman_assets.h"
#include "makehuman_joint_regressor.h"
#include "makehuman_skeleton.h"

namespace humanfit {
namespace {

using namespace makehuman;

// A head is reproduced to this (metres) if the nearest skin vertices surround it ...
constexpr double kHeadTolerance = 1e-4;
// ... and at worst to this if it is outside the skin (game_engine's Root, on the floor
// between the feet, 1.5 mm below the lowest skin vertex, is 3.6 mm from their hull).
constexpr double kOutsideTolerance = 0.01;
// Nearest skin vertices tried, in turn.
constexpr int kCandidateCounts[] = {32, 128, 512, 1024};
// Regressor weights below this are dropped (then the row is renormalised).
constexpr double kPruneWeight = 1e-6;

// Row `joint` of the regressor: the bone head, the mean of `head_vertices` (indices into all
// of base.obj's vertices), as weights over the skin vertices.
std::vector<std::pair<int, double>> headRow(const Points& mesh_vertices, const std::vector<int>& head_vertices,
                                            const std::string& where) {
  Eigen::Vector3d head = Eigen::Vector3d::Zero();
  bool all_skin = true;
  for (const int vertex : head_vertices) {
    head += mesh_vertices.row(vertex).transpose();
    all_skin = all_skin && vertex < kBodyVertexCount;
  }
  head /= static_cast<double>(head_vertices.size());
  std::vector<std::pair<int, double>> row;
  if (all_skin) {
    for (const int vertex : head_vertices) row.emplace_back(vertex, 1.0 / static_cast<double>(head_vertices.size()));
    return row;
  }
  std::vector<std::pair<double, int>> by_distance(kBodyVertexCount);
  for (int vertex = 0; vertex < kBodyVertexCount; ++vertex) {
    by_distance[vertex] = {(mesh_vertices.row(vertex).transpose() - head).squaredNorm(), vertex};
  }
  std::sort(by_distance.begin(), by_distance.end());
  double best_error = std::numeric_limits<double>::infinity();
  for (const int count : kCandidateCounts) {
    // Weights summing to one: sum_k r_k v_k - h = sum_k r_k (v_k - h), so the least-squares
    // matrix is built from the offsets to the head, with a zero right-hand side.
    Eigen::MatrixXd offsets(3, count);
    for (int k = 0; k < count; ++k) {
      offsets.col(k) = mesh_vertices.row(by_distance[k].second).transpose() - head;
    }
    Eigen::VectorXd weights =
        solveNonNegativeAffineLeastSquares(offsets.transpose() * offsets, Eigen::VectorXd::Zero(count), 0);
    weights = (weights.array() < kPruneWeight).select(0.0, weights);
    weights /= weights.sum();
    const double error = (offsets * weights).norm();
    if (error < best_error) {
      best_error = error;
      row.clear();
      for (int k = 0; k < count; ++k) {
        if (weights[k] > 0.0) row.emplace_back(by_distance[k].second, weights[k]);
      }
    }
    if (best_error <= kHeadTolerance) break;
  }
  if (!(best_error <= kOutsideTolerance)) {
    throw Error(where + ": its head is outside the skin: the nearest " + std::to_string(kCandidateCounts[3]) +
                " skin vertices reach it only to " + std::to_string(best_error * 1000.0) + " mm");
  }
  return row;
}

}  // namespace

BodyModel buildMakeHumanRigModel(const std::string& assets_directory, const std::string& rig_name) {
  requireAssetsDirectory(assets_directory);
  if (rig_name.empty()) throw Error("buildMakeHumanRigModel: no rig name given (e.g. cmu_mb, game_engine)");
  const BaseMesh base = readBaseMesh(assetPath(assets_directory, "3dobjs/base.obj"));
  const int num_mesh_vertices = static_cast<int>(base.vertices.rows());
  const VertexGroups groups =
      readVertexGroups(assetPath(assets_directory, "mesh_metadata/basemesh_vertex_groups.json"));
  const std::string rig_path = assetPath(assets_directory, "rigs/standard/rig." + rig_name + ".json");
  const std::string weights_path = assetPath(assets_directory, "rigs/standard/weights." + rig_name + ".json");
  const std::vector<RigBone> bones = readRig(rig_path, groups, num_mesh_vertices);
  Skeleton skeleton = buildRigSkeleton(bones, readSkinningWeights(weights_path, num_mesh_vertices), kBodyVertexCount,
                                       rig_path, weights_path);

  BodyModel model;
  model.template_vertices = base.vertices.topRows(kBodyVertexCount);
  model.faces = base.body_faces;
  model.shape_directions.resize(3 * kBodyVertexCount, 0);
  model.pose_directions.resize(3 * kBodyVertexCount, 0);
  model.skinning_weights = std::move(skeleton.skinning_weights);
  model.parents = std::move(skeleton.parents);
  model.joint_names = std::move(skeleton.joint_names);
  model.mirror = readMirror(assetPath(assets_directory, "mesh_metadata/hm08.mirror"), kBodyVertexCount);

  std::vector<Eigen::Triplet<double>> triplets;
  for (int joint = 0; joint < model.numJoints(); ++joint) {
    const std::string where = "'" + rig_path + "', bone '" + model.joint_names[joint] + "'";
    for (const auto& [vertex, weight] : headRow(base.vertices, skeleton.head_vertices[joint], where)) {
      triplets.emplace_back(joint, vertex, weight);
    }
  }
  model.joint_regressor.resize(model.numJoints(), kBodyVertexCount);
  model.joint_regressor.setFromTriplets(triplets.begin(), triplets.end());
  validateBodyModel(model, rig_path);
  return model;
}

}  // namespace humanfit
