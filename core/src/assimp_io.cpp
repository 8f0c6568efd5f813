// Reader for every format that is not one of the project's own (PLY, OBJ, OFF, XYZ), through
// Assimp: the scene's meshes become one welded triangle mesh in world coordinates, metres,
// +Y up.

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/Dense>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <sstream>
#include <vector>

#include "humanfit/core/error.h"
#include "mesh_formats.h"
#include "text_parsing.h"
#include "zip_members.h"

namespace humanfit::detail {
namespace {

// Triangulate: polygons become triangles (points and lines stay). GlobalScale: applies the
// scale the importer read from the file; in Assimp 5.2 only the FBX importer sets one
// (UnitScaleFactor / 100, FBX units being centimetres), and the step multiplies vertices and
// node translations by it. ValidateDataStructure: refuses indices out of range and the like.
constexpr unsigned kImportFlags = aiProcess_Triangulate | aiProcess_GlobalScale | aiProcess_ValidateDataStructure;

std::string shortNumber(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

// Assimp's message, cut short: some quote the rest of the file ("Cannot parse string \"...\"
// as a real number").
std::string assimpMessage(const char* message) {
  constexpr std::size_t kLongest = 200;
  std::string text = message;
  for (char& character : text) {
    if (static_cast<unsigned char>(character) < ' ') character = ' ';
  }
  if (text.size() > kLongest) text = text.substr(0, kLongest) + "...";
  return text;
}

Eigen::Matrix4d toEigen(const aiMatrix4x4& matrix) {
  Eigen::Matrix4d result;
  for (int row = 0; row < 4; ++row) {
    for (int column = 0; column < 4; ++column) result(row, column) = matrix[row][column];
  }
  return result;
}

// An FBX axis property (0, 1, 2 for X, Y, Z; signs +1 or -1), or `fallback` when absent.
int fbxAxisProperty(const aiScene& scene, const char* key, int fallback) {
  int32_t value = fallback;
  if (scene.mMetaData != nullptr) scene.mMetaData->Get(key, value);
  return value;
}

std::string axisName(int axis, int sign) { return std::string(sign < 0 ? "-" : "+") + "XYZ"[axis]; }

// The rotation (or, for a left-handed file, reflection) taking FBX's axes to humanfit's
// (+X right, +Y up, +Z front): its rows are the file's right (CoordAxis), up and front
// directions. Assimp 5.2 reads these properties but leaves the coordinates in the file's
// axes. Appends what was done to `description`.
Eigen::Matrix3d fbxAxes(const std::string& path, const aiScene& scene, std::string& description) {
  const std::array<const char*, 3> names = {"CoordAxis", "UpAxis", "FrontAxis"};
  const std::array<int, 3> defaults = {0, 1, 2};  // right X, up Y, front Z
  std::array<int, 3> axes{};
  std::array<int, 3> signs{};
  Eigen::Matrix3d rows = Eigen::Matrix3d::Zero();
  for (int k = 0; k < 3; ++k) {
    axes[k] = fbxAxisProperty(scene, names[k], defaults[k]);
    signs[k] = fbxAxisProperty(scene, (std::string(names[k]) + "Sign").c_str(), 1);
    if (axes[k] < 0 || axes[k] > 2 || (signs[k] != 1 && signs[k] != -1)) {
      throw Error(path + ": FBX " + names[k] + " " + std::to_string(axes[k]) + " with sign " +
                  std::to_string(signs[k]) + " is not an axis (0, 1 or 2, sign 1 or -1)");
    }
    rows(k, axes[k]) = signs[k];
  }
  if (axes[0] == axes[1] || axes[1] == axes[2] || axes[0] == axes[2]) {
    throw Error(path + ": FBX CoordAxis, UpAxis and FrontAxis (" + std::to_string(axes[0]) + ", " +
                std::to_string(axes[1]) + ", " + std::to_string(axes[2]) + ") are not three different axes");
  }
  if (!rows.isIdentity()) {
    description += "; axes (right " + axisName(axes[0], signs[0]) + ", up " + axisName(axes[1], signs[1]) + ", front " +
                   axisName(axes[2], signs[2]) + ") turned to right +X, up +Y, front +Z";
    if (rows.determinant() < 0) description += " (mirrored: the file is left-handed)";
  }
  return rows;
}

// The start tags ("<name ...") of the elements `element` in `xml`, in order. Enough for the
// two attributes the 3MF lookup reads; not an XML parser.
std::vector<std::string> startTags(const std::string& xml, const std::string& element) {
  std::vector<std::string> tags;
  const std::string opening = "<" + element;
  for (std::size_t at = xml.find(opening); at != std::string::npos; at = xml.find(opening, at + 1)) {
    const std::size_t after = at + opening.size();
    if (after < xml.size() && !std::isspace(static_cast<unsigned char>(xml[after])) && xml[after] != '>' &&
        xml[after] != '/') {
      continue;  // a longer name ("<modelx")
    }
    tags.push_back(xml.substr(at, xml.find('>', at) - at));
  }
  return tags;
}

// The value of the attribute `name` in a start tag (quoted with " or '), or "" without one.
std::string attribute(const std::string& tag, const std::string& name) {
  for (std::size_t at = tag.find(name); at != std::string::npos; at = tag.find(name, at + 1)) {
    std::size_t k = at + name.size();
    if (!std::isspace(static_cast<unsigned char>(tag[at - 1]))) continue;
    while (k < tag.size() && std::isspace(static_cast<unsigned char>(tag[k]))) ++k;
    if (k >= tag.size() || tag[k] != '=') continue;
    ++k;
    while (k < tag.size() && std::isspace(static_cast<unsigned char>(tag[k]))) ++k;
    if (k >= tag.size() || (tag[k] != '"' && tag[k] != '\'')) continue;
    const std::size_t close = tag.find(tag[k], k + 1);
    if (close == std::string::npos) return "";
    return tag.substr(k + 1, close - k - 1);
  }
  return "";
}

std::string zipMember(const std::string& path, zip_t* archive, const std::string& name) {
  const zip_int64_t index = zip_name_locate(archive, name.c_str(), 0);
  if (index < 0) throw Error(path + ": the 3MF package has no part '" + name + "'");
  return readZipMember(archive, static_cast<zip_uint64_t>(index), path + ": part '" + name + "'");
}

// 3MF states its unit on the <model> element of the package's root model part (the part
// _rels/.rels names with the 3dmodel relationship): micron, millimeter (when absent),
// centimeter, inch, foot or meter (3MF Core Specification). Assimp 5.2 reads the geometry
// but not the unit. Returns metres per unit and sets `unit` to the unit's name.
double threeMfMetresPerUnit(const std::string& path, std::string& unit) {
  int error_code = 0;
  ZipArchivePointer archive(zip_open(path.c_str(), ZIP_RDONLY, &error_code));
  if (!archive) throw Error(path + ": cannot open the 3MF package (a zip archive): " + libzipMessage(error_code));
  std::string model_part = "3D/3dmodel.model";
  for (const std::string& tag : startTags(zipMember(path, archive.get(), "_rels/.rels"), "Relationship")) {
    const std::string type = attribute(tag, "Type");
    const std::string kind = "/3dmodel";
    if (type.size() >= kind.size() && type.compare(type.size() - kind.size(), kind.size(), kind) == 0) {
      model_part = attribute(tag, "Target");
      if (!model_part.empty() && model_part[0] == '/') model_part.erase(0, 1);
      break;
    }
  }
  const std::vector<std::string> models = startTags(zipMember(path, archive.get(), model_part), "model");
  if (models.empty()) throw Error(path + ": part '" + model_part + "' has no <model> element");
  unit = attribute(models[0], "unit");
  if (unit.empty()) unit = "millimeter";
  const std::map<std::string, double> metres = {{"micron", 1e-6}, {"millimeter", 1e-3}, {"centimeter", 1e-2},
                                                {"inch", 0.0254}, {"foot", 0.3048},     {"meter", 1}};
  const auto found = metres.find(unit);
  if (found == metres.end()) {
    throw Error(path + ": 3MF unit '" + unit + "' is not micron, millimeter, centimeter, inch, foot or meter");
  }
  return found->second;
}

// What the file states about its unit and axes, and the transform that applies what Assimp
// does not (FBX axes, 3MF unit).
Eigen::Matrix4d sceneFrame(const std::string& path, const aiScene& scene, MeshFileUnits& units) {
  Eigen::Matrix4d frame = Eigen::Matrix4d::Identity();
  const std::string extension = lowercaseExtension(path);
  if (extension == ".fbx") {
    // Assimp 5.2 stores the property as a float.
    float centimetres_per_unit = 1;
    if (scene.mMetaData != nullptr) scene.mMetaData->Get("UnitScaleFactor", centimetres_per_unit);
    units.metres_per_unit = static_cast<double>(centimetres_per_unit) / 100;
    units.description = "FBX UnitScaleFactor " + shortNumber(centimetres_per_unit) +
                        ": 1 unit = " + shortNumber(units.metres_per_unit) + " m, scaled to metres";
    frame.topLeftCorner<3, 3>() = fbxAxes(path, scene, units.description);
  } else if (extension == ".gltf" || extension == ".glb") {
    units.description = "glTF: metres and +Y up by definition";
  } else if (extension == ".dae" || extension == ".zae") {
    // Assimp's COLLADA importer puts <unit> and <up_axis> into the root node's transform.
    units.metres_per_unit =
        std::cbrt(std::abs(toEigen(scene.mRootNode->mTransformation).topLeftCorner<3, 3>().determinant()));
    units.description = "COLLADA <unit>: 1 unit = " + shortNumber(units.metres_per_unit) +
                        " m, scaled to metres; <up_axis> turned to +Y up";
  } else if (extension == ".3mf") {
    std::string unit;
    units.metres_per_unit = threeMfMetresPerUnit(path, unit);
    units.description =
        "3MF unit " + unit + ": 1 unit = " + shortNumber(units.metres_per_unit) + " m, scaled to metres";
    frame.topLeftCorner<3, 3>() *= units.metres_per_unit;
  } else if (extension == ".stl") {
    units.description = "STL states no unit: coordinates taken as metres";
  } else {
    units.description = extension + " read through Assimp, no unit applied: coordinates taken as metres";
  }
  return frame;
}

// One use of a mesh in the scene: its index and the node's world transform.
struct MeshInstance {
  unsigned mesh;
  Eigen::Matrix4d world;
};

void collectInstances(const aiNode& node, const Eigen::Matrix4d& parent, std::vector<MeshInstance>& instances) {
  const Eigen::Matrix4d world = parent * toEigen(node.mTransformation);
  for (unsigned k = 0; k < node.mNumMeshes; ++k) instances.push_back({node.mMeshes[k], world});
  for (unsigned k = 0; k < node.mNumChildren; ++k) collectInstances(*node.mChildren[k], world, instances);
}

int triangleCount(const aiMesh& mesh) {
  int count = 0;
  for (unsigned f = 0; f < mesh.mNumFaces; ++f) count += mesh.mFaces[f].mNumIndices == 3;
  return count;
}

// The vertices welded so far, found by position: an open-addressing hash table of vertex
// indices keyed by the bits of the positions (-0 made +0, so that it equals +0).
class PositionIndex {
 public:
  // Room for `most` vertices without growing.
  explicit PositionIndex(std::size_t most) {
    std::size_t capacity = 16;
    while (capacity < 2 * most) capacity *= 2;
    slots_.assign(capacity, -1);
    keys_.reserve(most);
  }
  // The index of the vertex at `position`; a new one (the next index) when there is none.
  // `added` tells which.
  int find(const Eigen::Vector3d& position, bool& added) {
    Key key;
    for (int axis = 0; axis < 3; ++axis) {
      const double value = position[axis] + 0.0;
      std::memcpy(&key[axis], &value, sizeof value);
    }
    uint64_t hash = 1469598103934665603ull;
    for (const uint64_t word : key) hash = (hash ^ word ^ (word >> 32)) * 1099511628211ull;
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t slot = (hash ^ (hash >> 31)) & mask;; slot = (slot + 1) & mask) {
      if (slots_[slot] < 0) {
        slots_[slot] = static_cast<int>(keys_.size());
        keys_.push_back(key);
        added = true;
        return slots_[slot];
      }
      if (keys_[slots_[slot]] == key) {
        added = false;
        return slots_[slot];
      }
    }
  }

 private:
  using Key = std::array<uint64_t, 3>;
  std::vector<int> slots_;  // vertex index, or -1 for an empty slot
  std::vector<Key> keys_;   // per vertex
};

std::string countOf(int count, const char* noun) {
  return std::to_string(count) + " " + noun + (count == 1 ? "" : "s");
}

}  // namespace

bool assimpReadsExtension(const std::string& extension) {
  return !extension.empty() && Assimp::Importer().IsExtensionSupported(extension);
}

MeshFileData readWithAssimp(const std::string& path, MeshFileUnits& units) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, kImportFlags);
  if (scene == nullptr) throw Error("cannot read '" + path + "': " + assimpMessage(importer.GetErrorString()));
  if (scene->mRootNode == nullptr || scene->mNumMeshes == 0) {
    throw Error(path + ": has no meshes (no vertices, points or faces)");
  }
  const Eigen::Matrix4d frame = sceneFrame(path, *scene, units);
  std::vector<MeshInstance> instances;
  collectInstances(*scene->mRootNode, frame, instances);
  bool any_triangles = false;
  for (const MeshInstance& instance : instances) any_triangles |= triangleCount(*scene->mMeshes[instance.mesh]) > 0;

  // Welding: corners at bitwise-equal world positions become one vertex, whatever their
  // normals, colours or texture coordinates (FBX, glTF and STL store a vertex per face
  // corner, or per corner with a distinct normal). Equality without a tolerance: an exporter
  // repeats a vertex's floats exactly, and distinct vertices, however close, stay apart. Each
  // vertex sums its copies' normals and takes its first copy's colour.
  std::size_t corners = 0;
  for (const MeshInstance& instance : instances) corners += scene->mMeshes[instance.mesh]->mNumVertices;
  PositionIndex vertex_of(corners);
  RowAppender<Points> positions;
  std::vector<Eigen::Vector3d> normal_sums;
  std::vector<Eigen::Vector3d> first_normals;
  RowAppender<Points> colors;  // 0..1
  TriangleBuilder triangles;
  bool normals_everywhere = true;
  bool colors_everywhere = true;
  int points = 0;
  int lines = 0;
  std::vector<int> welded;
  for (const MeshInstance& instance : instances) {
    const aiMesh& mesh = *scene->mMeshes[instance.mesh];
    if (any_triangles && triangleCount(mesh) == 0) continue;
    normals_everywhere &= mesh.HasNormals();
    colors_everywhere &= mesh.HasVertexColors(0);
    const Eigen::Matrix3d linear = instance.world.topLeftCorner<3, 3>();
    const Eigen::Vector3d translation = instance.world.topRightCorner<3, 1>();
    const Eigen::Matrix3d normal_matrix = linear.inverse().transpose();
    welded.resize(mesh.mNumVertices);
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D& p = mesh.mVertices[v];
      const Eigen::Vector3d position = linear * Eigen::Vector3d(p.x, p.y, p.z) + translation;
      bool added = false;
      welded[v] = vertex_of.find(position, added);
      Eigen::Vector3d normal = Eigen::Vector3d::Zero();
      if (mesh.HasNormals()) {
        const aiVector3D& n = mesh.mNormals[v];
        normal = (normal_matrix * Eigen::Vector3d(n.x, n.y, n.z)).normalized();
      }
      if (added) {
        positions.append(position.x(), position.y(), position.z());
        normal_sums.push_back(normal);
        first_normals.push_back(normal);
        const aiColor4D color = mesh.HasVertexColors(0) ? mesh.mColors[0][v] : aiColor4D(0, 0, 0, 1);
        colors.append(color.r, color.g, color.b);
      } else {
        normal_sums[welded[v]] += normal;
      }
    }
    // A mirroring transform turns the faces inside out; swapping two corners turns them back.
    const bool mirrored = linear.determinant() < 0;
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices == 1) ++points;
      if (face.mNumIndices == 2) ++lines;
      if (face.mNumIndices != 3) continue;
      for (unsigned corner = 0; corner < 3; ++corner) {
        if (face.mIndices[corner] >= mesh.mNumVertices) {
          throw Error(path + ": face " + std::to_string(f) + " of mesh " + std::to_string(instance.mesh) +
                      " refers to vertex " + std::to_string(face.mIndices[corner]) + " but the mesh has " +
                      std::to_string(mesh.mNumVertices) + " vertices");
        }
      }
      const int corners[3] = {welded[face.mIndices[0]], welded[face.mIndices[mirrored ? 2 : 1]],
                              welded[face.mIndices[mirrored ? 1 : 2]]};
      triangles.addPolygon(corners, 3);
    }
  }

  MeshFileData data;
  data.vertices.points = positions.finish();
  data.faces = triangles.finish();
  if (normals_everywhere) {
    data.vertices.normals.resize(data.vertices.points.rows(), 3);
    for (std::size_t v = 0; v < normal_sums.size(); ++v) {
      const double length = normal_sums[v].norm();
      // Copies whose normals cancel out keep the first copy's.
      data.vertices.normals.row(v) = length > 1e-12 ? Eigen::Vector3d(normal_sums[v] / length) : first_normals[v];
    }
  }
  if (colors_everywhere) {
    const Points values = colors.finish();
    data.vertices.colors.resize(values.rows(), 3);
    for (Eigen::Index v = 0; v < values.rows(); ++v) {
      for (int channel = 0; channel < 3; ++channel)
        data.vertices.colors(v, channel) = colorByteFromText(values(v, channel), false);
    }
  }
  if (data.faces.rows() == 0) data.instead_of_faces = countOf(points, "point") + " and " + countOf(lines, "line");
  return data;
}

}  // namespace humanfit::detail
