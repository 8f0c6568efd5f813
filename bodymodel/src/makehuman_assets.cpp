#include "makehuman_assets.h"

#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "humanfit/core/error.h"

namespace humanfit {
namespace makehuman {
namespace {

const char* const kAssetsHint =
    "; set the environment variable HUMANFIT_ASSETS or configure with -DHUMANFIT_ASSETS= to "
    "the folder of the MakeHuman assets (the one holding 3dobjs/, rigs/, targets/, "
    "mesh_metadata/)";

std::ifstream openText(const std::string& path) {
  std::ifstream stream(path);
  if (!stream) throw Error("cannot open '" + path + "'" + kAssetsHint);
  return stream;
}

std::string location(const std::string& path, int line_number) {
  return "'" + path + "', line " + std::to_string(line_number);
}

// Parses "a", "a/b", "a/b/c" or "a//c" and returns the 0-based vertex index.
int objVertexIndex(const std::string& token, int num_vertices, const std::string& where) {
  const std::string index_text = token.substr(0, token.find('/'));
  int index = 0;
  try {
    std::size_t used = 0;
    index = std::stoi(index_text, &used);
    if (used != index_text.size()) throw std::invalid_argument(index_text);
  } catch (const std::exception&) {
    throw Error(where + ": expected a face vertex index, found '" + token + "'");
  }
  if (index < 0) index += num_vertices + 1;  // OBJ relative index
  if (index < 1 || index > num_vertices) {
    throw Error(where + ": face vertex index " + index_text + " is outside 1.." + std::to_string(num_vertices));
  }
  return index - 1;
}

}  // namespace

std::string assetPath(const std::string& assets_directory, const std::string& relative_path) {
  const std::string path = (std::filesystem::path(assets_directory) / relative_path).string();
  std::error_code ignored;
  if (!std::filesystem::exists(path, ignored)) {
    throw Error("MakeHuman asset file '" + path + "' does not exist" + kAssetsHint);
  }
  return path;
}

void requireAssetsDirectory(const std::string& assets_directory) {
  std::error_code ignored;
  if (assets_directory.empty() || !std::filesystem::is_directory(assets_directory, ignored)) {
    throw Error("MakeHuman assets folder '" + assets_directory + "' does not exist" + kAssetsHint);
  }
}

nlohmann::json readJsonFile(const std::string& path) {
  std::ifstream stream = openText(path);
  try {
    return nlohmann::json::parse(stream);
  } catch (const nlohmann::json::exception& error) {
    throw Error("cannot parse the JSON file '" + path + "': " + error.what());
  }
}

BaseMesh readBaseMesh(const std::string& path) {
  std::ifstream stream = openText(path);
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::string group;
  std::string line;
  int line_number = 0;
  while (std::getline(stream, line)) {
    ++line_number;
    if (line.size() < 2) continue;
    if (line[0] == 'v' && line[1] == ' ') {
      std::istringstream fields(line.substr(2));
      Eigen::Vector3d position;
      if (!(fields >> position.x() >> position.y() >> position.z())) {
        throw Error(location(path, line_number) + ": expected 'v x y z', found '" + line + "'");
      }
      vertices.push_back(position * kMetresPerAssetUnit);
    } else if (line[0] == 'g' && line[1] == ' ') {
      group = line.substr(2);
      while (!group.empty() && std::isspace(static_cast<unsigned char>(group.back()))) group.pop_back();
    } else if (line[0] == 'f' && line[1] == ' ' && group == "body") {
      // Faces come after all vertices in base.obj; an index beyond the vertices read so
      // far is reported as out of range.
      const int num_vertices = static_cast<int>(vertices.size());
      std::istringstream fields(line.substr(2));
      std::vector<int> polygon;
      std::string token;
      while (fields >> token) {
        polygon.push_back(objVertexIndex(token, num_vertices, location(path, line_number)));
      }
      if (polygon.size() < 3) {
        throw Error(location(path, line_number) + ": a face needs at least 3 vertices, found '" + line + "'");
      }
      for (const int vertex : polygon) {
        if (vertex >= kBodyVertexCount) {
          throw Error(location(path, line_number) + ": a face of group 'body' uses vertex " + std::to_string(vertex) +
                      ", expected only skin vertices 0.." + std::to_string(kBodyVertexCount - 1));
        }
      }
      // Fan triangulation keeps the OBJ winding: quad (a,b,c,d) -> (a,b,c), (a,c,d).
      for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
        triangles.emplace_back(polygon[0], polygon[k], polygon[k + 1]);
      }
    }
  }
  if (static_cast<int>(vertices.size()) < kBodyVertexCount) {
    throw Error("'" + path + "': expected the hm08 base mesh with at least " + std::to_string(kBodyVertexCount) +
                " vertices, found " + std::to_string(vertices.size()));
  }
  if (triangles.empty()) throw Error("'" + path + "': no faces in group 'body'");
  BaseMesh mesh;
  mesh.vertices.resize(static_cast<Eigen::Index>(vertices.size()), 3);
  for (std::size_t i = 0; i < vertices.size(); ++i) mesh.vertices.row(i) = vertices[i].transpose();
  mesh.body_faces.resize(static_cast<Eigen::Index>(triangles.size()), 3);
  for (std::size_t f = 0; f < triangles.size(); ++f) mesh.body_faces.row(f) = triangles[f].transpose();
  return mesh;
}

VertexGroups readVertexGroups(const std::string& path) {
  const nlohmann::json json = readJsonFile(path);
  if (!json.is_object()) throw Error("'" + path + "': expected a JSON object of vertex groups");
  VertexGroups groups;
  for (const auto& [name, ranges] : json.items()) {
    std::vector<int>& indices = groups[name];
    try {
      for (const auto& range : ranges) {
        const int first = range.at(0).get<int>();
        const int last = range.at(1).get<int>();
        for (int i = first; i <= last; ++i) indices.push_back(i);
      }
    } catch (const nlohmann::json::exception& error) {
      throw Error("'" + path + "', group '" + name + "': expected [[first, last], ...]: " + error.what());
    }
  }
  return groups;
}

std::vector<RigBone> readRig(const std::string& path, const VertexGroups& groups, int num_vertices) {
  const nlohmann::json json = readJsonFile(path);
  if (!json.is_object()) throw Error("'" + path + "': expected a JSON object of bones");
  std::vector<RigBone> bones;
  for (const auto& [name, description] : json.items()) {
    RigBone bone;
    bone.name = name;
    const std::string where = "'" + path + "', bone '" + name + "'";
    try {
      bone.parent = description.at("parent").get<std::string>();
      const nlohmann::json& head = description.at("head");
      bone.head_strategy = head.at("strategy").get<std::string>();
      if (bone.head_strategy == "CUBE") {
        const std::string cube = head.at("cube_name").get<std::string>();
        const auto group = groups.find(cube);
        if (group == groups.end()) {
          throw Error(where + ": joint cube '" + cube + "' is not a vertex group");
        }
        bone.head_vertices = group->second;
      } else if (bone.head_strategy == "MEAN") {
        bone.head_vertices = head.at("vertex_indices").get<std::vector<int>>();
      } else {
        throw Error(where + ": head strategy '" + bone.head_strategy + "' is not supported, expected CUBE or MEAN");
      }
      const std::vector<double> blender = head.at("default_position").get<std::vector<double>>();
      if (blender.size() != 3) throw Error(where + ": default_position needs 3 numbers");
      // Blender (x, y, z) = (x, -z, y) in the OBJ frame, already in metres.
      bone.default_head_position = Eigen::Vector3d(blender[0], blender[2], -blender[1]);
    } catch (const nlohmann::json::exception& error) {
      throw Error(where + ": " + error.what());
    }
    if (bone.head_vertices.empty()) throw Error(where + ": the head has no vertices");
    for (const int vertex : bone.head_vertices) {
      if (vertex < 0 || vertex >= num_vertices) {
        throw Error(where + ": head vertex " + std::to_string(vertex) + " is outside 0.." +
                    std::to_string(num_vertices - 1));
      }
    }
    bones.push_back(std::move(bone));
  }
  return bones;
}

BoneWeights readSkinningWeights(const std::string& path, int num_vertices) {
  const nlohmann::json json = readJsonFile(path);
  if (!json.is_object() || !json.contains("weights") || !json["weights"].is_object()) {
    throw Error("'" + path + "': expected an object with a 'weights' object");
  }
  BoneWeights weights;
  for (const auto& [bone, entries] : json["weights"].items()) {
    std::vector<std::pair<int, double>>& list = weights[bone];
    try {
      for (const auto& entry : entries) {
        const int vertex = entry.at(0).get<int>();
        const double weight = entry.at(1).get<double>();
        if (vertex < 0 || vertex >= num_vertices) {
          throw Error("'" + path + "', bone '" + bone + "': vertex " + std::to_string(vertex) + " is outside 0.." +
                      std::to_string(num_vertices - 1));
        }
        if (!(weight >= 0.0)) {
          throw Error("'" + path + "', bone '" + bone + "', vertex " + std::to_string(vertex) +
                      ": expected a non-negative weight, found " + std::to_string(weight));
        }
        list.emplace_back(vertex, weight);
      }
    } catch (const nlohmann::json::exception& error) {
      throw Error("'" + path + "', bone '" + bone + "': expected [[vertex, weight], ...]: " + error.what());
    }
  }
  return weights;
}

std::vector<int> readMirror(const std::string& path, int num_body_vertices) {
  std::ifstream stream = openText(path);
  std::vector<int> mirror(num_body_vertices, -1);
  std::string line;
  int line_number = 0;
  while (std::getline(stream, line)) {
    ++line_number;
    std::istringstream fields(line);
    int vertex = 0;
    int image = 0;
    if (!(fields >> vertex)) continue;  // blank line
    if (!(fields >> image)) {
      throw Error(location(path, line_number) + ": expected 'vertex mirror side', found '" + line + "'");
    }
    if (vertex < 0 || vertex >= num_body_vertices) continue;  // helper geometry
    if (image < 0 || image >= num_body_vertices) {
      throw Error(location(path, line_number) + ": body vertex " + std::to_string(vertex) + " mirrors to " +
                  std::to_string(image) + ", outside the body 0.." + std::to_string(num_body_vertices - 1));
    }
    mirror[vertex] = image;
  }
  for (int i = 0; i < num_body_vertices; ++i) {
    if (mirror[i] < 0) throw Error("'" + path + "': body vertex " + std::to_string(i) + " has no mirror");
  }
  return mirror;
}

}  // namespace makehuman
}  // namespace humanfit
