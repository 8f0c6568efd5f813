#pragma once
// Private to humanfit_bodymodel: readers of the MakeHuman asset files (see
// ../shared/assets/makehuman/README.md). Every reader converts to humanfit's frame on the
// way in: metres (the assets are in decimetres), +Y up, facing +Z (the base mesh already
// is), so nothing downstream deals with asset units. Each reader throws humanfit::Error
// naming the file (and line or element) when the file is missing or malformed.

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "humanfit/core/mesh.h"

namespace humanfit {
namespace makehuman {

// Vertices 0..kBodyVertexCount-1 of hm08 are the skin; higher ones are helper geometry
// and the joint cubes.
constexpr int kBodyVertexCount = 13380;
// Asset units (decimetres) to metres.
constexpr double kMetresPerAssetUnit = 0.1;

// "<assets_directory>/<relative_path>" after checking it exists; otherwise throws an Error
// naming the path and saying how to point humanfit at the assets.
std::string assetPath(const std::string& assets_directory, const std::string& relative_path);

// Throws the same kind of Error if the folder itself does not exist.
void requireAssetsDirectory(const std::string& assets_directory);

// Parses a JSON file; throws an Error naming the file if it cannot be read or parsed.
nlohmann::json readJsonFile(const std::string& path);

struct BaseMesh {
  // #V by 3, all vertices of base.obj (skin, helpers, joint cubes), metres.
  Points vertices;
  // #F by 3: the quads of group `body`, each split into two triangles (a,b,c), (a,c,d).
  Triangles body_faces;
};

// Reads 3dobjs/base.obj. Throws if a face of group `body` uses a vertex >= kBodyVertexCount.
BaseMesh readBaseMesh(const std::string& path);

// Named vertex index sets of mesh_metadata/basemesh_vertex_groups.json, ranges expanded.
using VertexGroups = std::map<std::string, std::vector<int>>;
VertexGroups readVertexGroups(const std::string& path);

struct RigBone {
  std::string name;
  std::string parent;  // empty for the root bone
  // Vertices whose mean is the bone head (the joint cube's, or `vertex_indices`).
  std::vector<int> head_vertices;
  // "CUBE" or "MEAN".
  std::string head_strategy;
  // The rig's `default_position` of the head converted to humanfit's frame, metres.
  // Blender is Z-up and its y points backwards: (x, y, z)_blender = (x, -z, y)_obj * 0.1,
  // checked against base.obj with MakeHuman's default macro values to 1e-7 m
  // (test MakeHumanAssets.RigDefaultPositionsMatchTheDefaultBody).
  Eigen::Vector3d default_head_position = Eigen::Vector3d::Zero();
};

// Reads rigs/standard/rig.<name>.json; bones in the file's (alphabetical) order.
std::vector<RigBone> readRig(const std::string& path, const VertexGroups& groups, int num_vertices);

// weights[bone] = (vertex, weight) pairs, as in rigs/standard/weights.<name>.json.
using BoneWeights = std::map<std::string, std::vector<std::pair<int, double>>>;
BoneWeights readSkinningWeights(const std::string& path, int num_vertices);

// Reads mesh_metadata/hm08.mirror (lines "i j side") and returns mirror[i] for the
// num_body_vertices first vertices; throws if one of them has no mirror or a mirror
// outside that range.
std::vector<int> readMirror(const std::string& path, int num_body_vertices);

}  // namespace makehuman
}  // namespace humanfit
