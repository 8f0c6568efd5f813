#pragma once
// Writes a triangle mesh as a binary FBX file by hand, independently of the code under test
// (Assimp 5.2's own binary FBX exporter writes files its importer refuses): for the FBX
// reading test and bench_mesh_formats. Values are written in the host's byte order, which FBX
// (little-endian) matches on the hosts humanfit runs on (x86-64, arm64).

#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "humanfit/core/mesh.h"

namespace humanfit::testing {

// A binary FBX node: its properties (encoded) and child nodes.
struct FbxNode {
  std::string name;
  std::string properties;
  std::uint32_t property_count = 0;
  std::vector<FbxNode> children;

  explicit FbxNode(std::string node_name) : name(std::move(node_name)) {}
  template <typename T>
  void raw(T value) {
    properties.append(reinterpret_cast<const char*>(&value), sizeof value);
  }
  FbxNode& integer(std::int32_t value) { return typed('I', value); }
  FbxNode& id(std::int64_t value) { return typed('L', value); }
  FbxNode& number(double value) { return typed('D', value); }
  FbxNode& text(const std::string& value) {
    ++property_count;
    properties += 'S';
    raw(static_cast<std::uint32_t>(value.size()));
    properties += value;
    return *this;
  }
  // An uncompressed array ('d' doubles, 'i' int32).
  template <typename T>
  FbxNode& array(char type, const std::vector<T>& values) {
    ++property_count;
    properties += type;
    raw(static_cast<std::uint32_t>(values.size()));
    raw(std::uint32_t{0});
    raw(static_cast<std::uint32_t>(values.size() * sizeof(T)));
    properties.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
    return *this;
  }
  FbxNode& child(const std::string& child_name) { return children.emplace_back(child_name); }

  template <typename T>
  FbxNode& typed(char type, T value) {
    ++property_count;
    properties += type;
    raw(value);
    return *this;
  }
  // FBX 7400 records: end offset, property count, property bytes (uint32 each), name; then
  // the properties, the children and, after children, a 13-byte null record.
  void write(std::string& out) const {
    const std::size_t start = out.size();
    out.append(12, '\0');
    out += static_cast<char>(name.size());
    out += name;
    out += properties;
    for (const FbxNode& node : children) node.write(out);
    if (!children.empty()) out.append(13, '\0');
    const std::uint32_t header[3] = {static_cast<std::uint32_t>(out.size()), property_count,
                                     static_cast<std::uint32_t>(properties.size())};
    std::memcpy(&out[start], header, sizeof header);
  }
};

// The mesh as a binary FBX file (version 7400, arrays uncompressed) as exporters write one:
// `unit_scale_factor` (centimetres per unit), the default axes (+Y up), control points,
// polygons and, when the mesh has them, normals per polygon corner.
inline std::string binaryFbx(const TriangleMesh& mesh, double unit_scale_factor) {
  std::vector<double> positions(mesh.vertices.data(), mesh.vertices.data() + mesh.vertices.size());
  std::vector<std::int32_t> polygons;
  std::vector<double> normals;
  for (int f = 0; f < mesh.numFaces(); ++f) {
    for (int corner = 0; corner < 3; ++corner) {
      const int vertex = mesh.faces(f, corner);
      polygons.push_back(corner < 2 ? vertex : -vertex - 1);  // the last corner of a polygon is stored as -index - 1
      for (int axis = 0; axis < 3 && mesh.hasNormals(); ++axis) normals.push_back(mesh.normals(vertex, axis));
    }
  }
  std::vector<FbxNode> nodes;
  nodes.reserve(4);  // the references below stay valid
  FbxNode& header = nodes.emplace_back("FBXHeaderExtension");
  header.child("FBXHeaderVersion").integer(1003);
  header.child("FBXVersion").integer(7400);
  FbxNode& settings = nodes.emplace_back("GlobalSettings");
  settings.child("Version").integer(1000);
  settings.child("Properties70")
      .child("P")
      .text("UnitScaleFactor")
      .text("double")
      .text("Number")
      .text("")
      .number(unit_scale_factor);
  FbxNode& objects = nodes.emplace_back("Objects");
  FbxNode& geometry = objects.child("Geometry").id(1).text(std::string("Torus\0\1Geometry", 15)).text("Mesh");
  geometry.child("Vertices").array('d', positions);
  geometry.child("PolygonVertexIndex").array('i', polygons);
  if (mesh.hasNormals()) {
    FbxNode& normal_layer = geometry.child("LayerElementNormal").integer(0);
    normal_layer.child("Version").integer(101);
    normal_layer.child("MappingInformationType").text("ByPolygonVertex");
    normal_layer.child("ReferenceInformationType").text("Direct");
    normal_layer.child("Normals").array('d', normals);
    FbxNode& layer = geometry.child("Layer").integer(0);
    layer.child("Version").integer(100);
    FbxNode& element = layer.child("LayerElement");
    element.child("Type").text("LayerElementNormal");
    element.child("TypedIndex").integer(0);
  }
  objects.child("Model").id(2).text(std::string("Torus\0\1Model", 12)).text("Mesh").child("Version").integer(232);
  FbxNode& connections = nodes.emplace_back("Connections");
  connections.child("C").text("OO").id(2).id(0);
  connections.child("C").text("OO").id(1).id(2);

  std::string out("Kaydara FBX Binary  \0\x1a\0", 23);
  const std::uint32_t version = 7400;
  out.append(reinterpret_cast<const char*>(&version), sizeof version);
  for (const FbxNode& node : nodes) node.write(out);
  out.append(13, '\0');
  return out;
}

}  // namespace humanfit::testing
