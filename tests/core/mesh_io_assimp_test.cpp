// Formats read through Assimp: STL (ascii, binary), glTF and GLB, FBX, COLLADA, 3MF, written
// by hand here; welding, node transforms, units, axes, points-only files and malformed files.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include <zip.h>

#include "humanfit/core/mesh_io.h"
#include "mesh_io_test_helpers.h"
#include "test_support/fbx_writer.h"

namespace humanfit {
namespace {

using testing::ByteBuilder;
using testing::errorMessage;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using testing::TemporaryDirectory;
using testing::writeFileBytes;

// A tetrahedron with outward faces: (0,0,0), (1,0,0), (0,1,0), (0,0,1).
const std::array<std::array<Eigen::Vector3d, 3>, 4> kTetrahedron = {{
    {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(1, 0, 0)},
    {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 0, 1)},
    {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 1, 0)},
    {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, 1)},
}};

Eigen::Vector3d facetNormal(const std::array<Eigen::Vector3d, 3>& facet) {
  return (facet[1] - facet[0]).cross(facet[2] - facet[0]).normalized();
}

std::string asciiStl() {
  std::ostringstream text;
  text << "solid tetrahedron\n";
  for (const auto& facet : kTetrahedron) {
    const Eigen::Vector3d normal = facetNormal(facet);
    text << "  facet normal " << normal.x() << " " << normal.y() << " " << normal.z() << "\n    outer loop\n";
    for (const Eigen::Vector3d& corner : facet)
      text << "      vertex " << corner.x() << " " << corner.y() << " " << corner.z() << "\n";
    text << "    endloop\n  endfacet\n";
  }
  text << "endsolid tetrahedron\n";
  return text.str();
}

std::string binaryStl() {
  ByteBuilder bytes(false);
  for (int k = 0; k < 80; ++k) bytes.put<char>(k < 6 ? "binary"[k] : ' ');
  bytes.put<std::uint32_t>(kTetrahedron.size());
  for (const auto& facet : kTetrahedron) {
    const Eigen::Vector3d normal = facetNormal(facet);
    for (int axis = 0; axis < 3; ++axis) bytes.put(static_cast<float>(normal[axis]));
    for (const Eigen::Vector3d& corner : facet) {
      for (int axis = 0; axis < 3; ++axis) bytes.put(static_cast<float>(corner[axis]));
    }
    bytes.put<std::uint16_t>(0);
  }
  return bytes.bytes();
}

// The tetrahedron as STL stores it (12 corners) read back: 4 vertices in order of first
// use, the file's faces, each vertex's normal the normalised sum of its faces' normals.
void expectWeldedTetrahedron(const std::string& path) {
  MeshFileUnits units;
  const TriangleMesh mesh = readMesh(path, &units);
  Points vertices(4, 3);
  vertices << 0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 0, 1;
  Triangles faces(4, 3);
  faces << 0, 1, 2, 0, 2, 3, 0, 3, 1, 2, 1, 3;
  EXPECT_EQ(mesh.vertices, vertices);
  EXPECT_EQ(mesh.faces, faces);
  ASSERT_TRUE(mesh.hasNormals());
  for (int v = 0; v < 4; ++v) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int f = 0; f < 4; ++f) {
      if ((faces.row(f).array() == v).any()) sum += facetNormal(kTetrahedron[f]);
    }
    EXPECT_LT((mesh.normals.row(v).transpose() - sum.normalized()).norm(), 1e-6) << "vertex " << v;
  }
  EXPECT_EQ(units.metres_per_unit, 1);
  EXPECT_EQ(units.description, "STL states no unit: coordinates taken as metres");
}

TEST(AssimpRead, AsciiStlIsWeldedIntoOneVertexPerCorner) {
  TemporaryDirectory folder;
  const std::string path = folder.file("tetrahedron.stl");
  writeFileBytes(path, asciiStl());
  EXPECT_TRUE(fileHasFaces(path));
  expectWeldedTetrahedron(path);
}

TEST(AssimpRead, BinaryStlIsWeldedIntoOneVertexPerCorner) {
  TemporaryDirectory folder;
  const std::string path = folder.file("tetrahedron.STL");
  writeFileBytes(path, binaryStl());
  expectWeldedTetrahedron(path);
  Triangles faces;
  const PointCloud cloud = readPointCloud(path, faces);
  EXPECT_EQ(cloud.numPoints(), 4);
  EXPECT_EQ(faces.rows(), 4);
}

std::string base64(const std::string& bytes) {
  static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string text;
  for (std::size_t k = 0; k < bytes.size(); k += 3) {
    const std::size_t count = std::min<std::size_t>(3, bytes.size() - k);
    std::uint32_t word = 0;
    for (std::size_t j = 0; j < 3; ++j) word = word << 8 | (j < count ? static_cast<unsigned char>(bytes[k + j]) : 0);
    for (std::size_t j = 0; j < 4; ++j) text += j <= count ? alphabet[(word >> (18 - 6 * j)) & 63] : '=';
  }
  return text;
}

// The unit cube [0,1]^3 as glTF stores it: 4 vertices per side, each with the side's normal
// (24 vertices, 12 triangles), in a buffer of positions, normals and uint16 indices.
std::string cubeBuffer() {
  ByteBuilder positions(false), normals(false), indices(false);
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Vector3d u = Eigen::Vector3d::Unit((axis + 1) % 3), v = Eigen::Vector3d::Unit((axis + 2) % 3);
    for (int side = 0; side < 2; ++side) {
      const Eigen::Vector3d base = side * Eigen::Vector3d::Unit(axis);
      // Counter-clockwise seen from outside: u then v on the +axis side, v then u on the other.
      const std::array<Eigen::Vector3d, 4> corners =
          side ? std::array<Eigen::Vector3d, 4>{base, base + u, base + u + v, base + v}
               : std::array<Eigen::Vector3d, 4>{base, base + v, base + u + v, base + u};
      const std::uint16_t first = static_cast<std::uint16_t>((axis * 2 + side) * 4);
      for (const Eigen::Vector3d& corner : corners) {
        for (int c = 0; c < 3; ++c) positions.put(static_cast<float>(corner[c]));
        for (int c = 0; c < 3; ++c) normals.put(static_cast<float>(c == axis ? 2 * side - 1 : 0));
      }
      for (const int corner : {0, 1, 2, 0, 2, 3}) indices.put<std::uint16_t>(first + corner);
    }
  }
  return positions.bytes() + normals.bytes() + indices.bytes();
}

// A glTF document: the cube mesh under a node scaled by 2 whose child is translated by
// (1, 0, 0); `buffer` is the "buffers" entry.
std::string cubeGltfJson(const std::string& buffer) {
  return R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
  "nodes": [{"scale": [2, 2, 2], "children": [1]}, {"translation": [1, 0, 0], "mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2}]}],
  "buffers": [)" +
         buffer + R"(],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 288}, {"buffer": 0, "byteOffset": 288, "byteLength": 288},
                  {"buffer": 0, "byteOffset": 576, "byteLength": 72}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 24, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 1]},
                {"bufferView": 1, "componentType": 5126, "count": 24, "type": "VEC3"},
                {"bufferView": 2, "componentType": 5123, "count": 36, "type": "SCALAR"}]})";
}

std::string cubeGltf() {
  const std::string buffer = cubeBuffer();
  return cubeGltfJson(R"({"byteLength": )" + std::to_string(buffer.size()) +
                      R"(, "uri": "data:application/octet-stream;base64,)" + base64(buffer) + "\"}");
}

std::string cubeGlb() {
  std::string json = cubeGltfJson(R"({"byteLength": )" + std::to_string(cubeBuffer().size()) + "}");
  json.resize((json.size() + 3) / 4 * 4, ' ');
  const std::string buffer = cubeBuffer();  // 648 bytes, a multiple of 4
  ByteBuilder bytes(false);
  bytes.put<std::uint32_t>(0x46546C67)
      .put<std::uint32_t>(2)
      .put<std::uint32_t>(12 + 8 + json.size() + 8 + buffer.size());
  bytes.put<std::uint32_t>(json.size()).put<std::uint32_t>(0x4E4F534A);
  std::string glb = bytes.bytes() + json;
  ByteBuilder chunk(false);
  chunk.put<std::uint32_t>(buffer.size()).put<std::uint32_t>(0x004E4942);
  return glb + chunk.bytes() + buffer;
}

// The cube read back: its 8 corners at 2 * (corner + (1, 0, 0)), each once, with the
// diagonal normal; 12 outward faces forming a closed surface.
void expectWeldedCube(const std::string& path) {
  MeshFileUnits units;
  const TriangleMesh mesh = readMesh(path, &units);
  ASSERT_EQ(mesh.numVertices(), 8);
  ASSERT_EQ(mesh.numFaces(), 12);
  ASSERT_TRUE(mesh.hasNormals());
  const Eigen::RowVector3d centre(3, 1, 1);
  std::set<std::array<double, 3>> corners;
  for (int v = 0; v < 8; ++v) {
    const Eigen::RowVector3d offset = mesh.vertices.row(v) - centre;
    EXPECT_EQ(offset.cwiseAbs(), Eigen::RowVector3d(1, 1, 1)) << "vertex " << v;
    EXPECT_LT((mesh.normals.row(v) - offset / std::sqrt(3.0)).norm(), 1e-6) << "vertex " << v;
    corners.insert({offset.x(), offset.y(), offset.z()});
  }
  EXPECT_EQ(corners.size(), 8u);
  std::map<std::pair<int, int>, int> edge_uses;
  for (int f = 0; f < 12; ++f) {
    const Eigen::RowVector3d a = mesh.vertices.row(mesh.faces(f, 0)), b = mesh.vertices.row(mesh.faces(f, 1)),
                             c = mesh.vertices.row(mesh.faces(f, 2));
    EXPECT_GT((b - a).cross(c - a).dot((a + b + c) / 3 - centre), 0) << "face " << f << " points inwards";
    for (int k = 0; k < 3; ++k) {
      const int from = mesh.faces(f, k), to = mesh.faces(f, (k + 1) % 3);
      ++edge_uses[{std::min(from, to), std::max(from, to)}];
    }
  }
  EXPECT_EQ(edge_uses.size(), 18u);
  for (const auto& [edge, uses] : edge_uses) EXPECT_EQ(uses, 2) << "edge " << edge.first << "-" << edge.second;
  EXPECT_EQ(units.metres_per_unit, 1);
  EXPECT_EQ(units.description, "glTF: metres and +Y up by definition");
}

TEST(AssimpRead, GltfNodeTransformsAppliedAndSplitVerticesWelded) {
  TemporaryDirectory folder;
  const std::string path = folder.file("cube.gltf");
  writeFileBytes(path, cubeGltf());
  expectWeldedCube(path);
}

TEST(AssimpRead, GlbLikeGltf) {
  TemporaryDirectory folder;
  const std::string path = folder.file("cube.glb");
  writeFileBytes(path, cubeGlb());
  expectWeldedCube(path);
}

TEST(AssimpRead, GltfWithOnlyPointsIsAPointCloudWithItsColours) {
  TemporaryDirectory folder;
  const std::string path = folder.file("points.gltf");
  ByteBuilder buffer(false);
  for (const float value : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) buffer.put(value);
  // COLOR_0, RGBA: red, green, a grey of 0.5.
  for (const float value : {1.f, 0.f, 0.f, 1.f, 0.f, 1.f, 0.f, 1.f, .5f, .5f, .5f, 1.f}) buffer.put(value);
  writeFileBytes(path, R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "COLOR_0": 1}, "mode": 0}]}],
  "buffers": [{"byteLength": 84, "uri": "data:application/octet-stream;base64,)" +
                           base64(buffer.bytes()) + R"("}],
  "bufferViews": [{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 48}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC4"}]})");
  EXPECT_FALSE(fileHasFaces(path));
  EXPECT_EQ(errorMessage([&] { readMesh(path); }),
            path + ": has no faces (only 3 points and 0 lines); read it as a point cloud");
  Triangles faces;
  const PointCloud cloud = readPointCloud(path, faces);
  Points expected(3, 3);
  expected << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  EXPECT_EQ(cloud.points, expected);
  EXPECT_EQ(faces.rows(), 0);
  ASSERT_TRUE(cloud.hasColors());
  Eigen::Matrix3i colours;
  colours << 255, 0, 0, 0, 255, 0, 128, 128, 128;
  EXPECT_EQ(cloud.colors.cast<int>(), colours);
}

// A quad in an ascii FBX file: `unit_scale` centimetres per unit, Z up (3ds Max's axes), its
// model translated by 10 units along X.
std::string quadFbx(double unit_scale) {
  return R"(; FBX 7.5.0 project file
FBXHeaderExtension:  {
	FBXHeaderVersion: 1003
	FBXVersion: 7500
}
GlobalSettings:  {
	Version: 1000
	Properties70:  {
		P: "UpAxis", "int", "Integer", "", 2
		P: "UpAxisSign", "int", "Integer", "", 1
		P: "FrontAxis", "int", "Integer", "", 1
		P: "FrontAxisSign", "int", "Integer", "", -1
		P: "CoordAxis", "int", "Integer", "", 0
		P: "CoordAxisSign", "int", "Integer", "", 1
		P: "UnitScaleFactor", "double", "Number", "", )" +
         std::to_string(unit_scale) + R"(
	}
}
Objects:  {
	Geometry: 1, "Geometry::", "Mesh" {
		Vertices: *12 {
			a: 0,0,0,1,0,0,1,1,0,0,1,0
		}
		PolygonVertexIndex: *4 {
			a: 0,1,2,-4
		}
	}
	Model: 2, "Model::Quad", "Mesh" {
		Properties70:  {
			P: "Lcl Translation", "Lcl Translation", "", "A", 10, 0, 0
		}
	}
}
Connections:  {
	C: "OO", 2, 0
	C: "OO", 1, 2
}
)";
}

TEST(AssimpRead, FbxUnitScaleAndAxesBringTheFileToMetresAndYUp) {
  TemporaryDirectory folder;
  const std::string path = folder.file("quad.fbx");
  writeFileBytes(path, quadFbx(2.54));
  MeshFileUnits units;
  const TriangleMesh mesh = readMesh(path, &units);
  // Inches: (10, 0, 0) .. (11, 1, 0) become 0.254 .. 0.2794 m; Z up turns file +Y into -Z.
  Points expected(4, 3);
  expected << 0.254, 0, 0, 0.2794, 0, 0, 0.2794, 0, -0.0254, 0.254, 0, -0.0254;
  ASSERT_EQ(mesh.numVertices(), 4);
  EXPECT_LT((mesh.vertices - expected).cwiseAbs().maxCoeff(), 1e-6) << mesh.vertices;
  EXPECT_EQ(mesh.numFaces(), 2);
  EXPECT_NEAR(units.metres_per_unit, 0.0254, 1e-9);  // Assimp holds the factor as a float
  EXPECT_EQ(units.description,
            "FBX UnitScaleFactor 2.54: 1 unit = 0.0254 m, scaled to metres; axes (right +X, up +Z, front -Y) turned to "
            "right +X, up +Y, front +Z");

  writeFileBytes(path, quadFbx(1));
  const TriangleMesh centimetres = readMesh(path, &units);
  EXPECT_LT((centimetres.vertices - expected / 2.54).cwiseAbs().maxCoeff(), 1e-6) << centimetres.vertices;
  EXPECT_EQ(units.metres_per_unit, 0.01);
}

TEST(AssimpRead, BinaryFbxWeldedWithItsNormalsAndUnit) {
  // The tetrahedron in inches with a normal per vertex; FBX stores positions per vertex and
  // normals per face corner, which Assimp splits into 12 vertices.
  TriangleMesh tetrahedron;
  tetrahedron.vertices.resize(4, 3);
  tetrahedron.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  tetrahedron.faces.resize(4, 3);
  tetrahedron.faces << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  tetrahedron.normals = tetrahedron.vertices.rowwise() - Eigen::RowVector3d(0.25, 0.25, 0.25);
  tetrahedron.normals.rowwise().normalize();
  TemporaryDirectory folder;
  const std::string path = folder.file("tetrahedron.fbx");
  writeFileBytes(path, testing::binaryFbx(tetrahedron, 2.54));
  MeshFileUnits units;
  const TriangleMesh mesh = readMesh(path, &units);
  // Vertices come in the order the faces first use them: 0, 2, 1, 3.
  const std::vector<int> order = {0, 2, 1, 3};
  ASSERT_EQ(mesh.numVertices(), 4);
  ASSERT_TRUE(mesh.hasNormals());
  for (int v = 0; v < 4; ++v) {
    EXPECT_LT((mesh.vertices.row(v) - 0.0254 * tetrahedron.vertices.row(order[v])).norm(), 1e-7) << "vertex " << v;
    EXPECT_LT((mesh.normals.row(v) - tetrahedron.normals.row(order[v])).norm(), 1e-6) << "vertex " << v;
  }
  Triangles faces(4, 3);
  faces << 0, 1, 2, 0, 2, 3, 0, 3, 1, 2, 1, 3;
  EXPECT_EQ(mesh.faces, faces);
  EXPECT_EQ(units.description, "FBX UnitScaleFactor 2.54: 1 unit = 0.0254 m, scaled to metres");
}

TEST(AssimpRead, ColladaUnitAndUpAxisApplied) {
  TemporaryDirectory folder;
  const std::string path = folder.file("triangle.dae");
  writeFileBytes(path, R"(<?xml version="1.0" encoding="UTF-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="centimeter" meter="0.01"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="9">0 0 0 100 0 0 0 0 200</float_array>
      <technique_common><accessor count="3" source="#pa" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="1"><input offset="0" semantic="VERTEX" source="#v"/><p>0 1 2</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node></visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)");
  MeshFileUnits units;
  const TriangleMesh mesh = readMesh(path, &units);
  Points expected(3, 3);
  expected << 0, 0, 0, 1, 0, 0, 0, 2, 0;
  EXPECT_LT((mesh.vertices - expected).cwiseAbs().maxCoeff(), 1e-6) << mesh.vertices;
  EXPECT_NEAR(units.metres_per_unit, 0.01, 1e-9);
  EXPECT_THAT(units.description, StartsWith("COLLADA <unit>: 1 unit = 0.01 m"));
}

// Writes a zip archive of `members` (name, contents).
void writeZip(const std::string& path, const std::vector<std::pair<std::string, std::string>>& members) {
  int error = 0;
  zip_t* archive = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
  ASSERT_NE(archive, nullptr) << error;
  for (const auto& [name, contents] : members) {
    zip_source_t* source = zip_source_buffer(archive, contents.data(), contents.size(), 0);
    ASSERT_GE(zip_file_add(archive, name.c_str(), source, 0), 0) << zip_strerror(archive);
  }
  ASSERT_EQ(zip_close(archive), 0);
}

// A 3MF package of a tetrahedron 100 units across whose build item is moved 50 units along
// X; `unit_attribute` is written into <model> as it is (" unit=\"centimeter\"" or nothing).
// The model part is named by _rels/.rels after a thumbnail's relationship.
void write3mf(const std::string& path, const std::string& unit_attribute) {
  writeZip(path, {{"[Content_Types].xml", R"(<?xml version="1.0" encoding="UTF-8"?>
<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">
<Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>
<Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/></Types>)"},
                  {"_rels/.rels", R"(<?xml version="1.0" encoding="UTF-8"?>
<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">
<Relationship Target="/Metadata/thumbnail.png" Id="rel1" Type="http://schemas.openxmlformats.org/package/2006/relationships/metadata/thumbnail"/>
<Relationship Target="/3D/body.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>
</Relationships>)"},
                  {"3D/body.model", R"(<?xml version="1.0" encoding="UTF-8"?>
<model)" + unit_attribute + R"( xml:lang="en-US" xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02">
<resources><object id="1" type="model"><mesh><vertices>
<vertex x="0" y="0" z="0"/><vertex x="100" y="0" z="0"/><vertex x="0" y="100" z="0"/><vertex x="0" y="0" z="100"/>
</vertices><triangles><triangle v1="0" v2="2" v3="1"/><triangle v1="0" v2="1" v3="3"/><triangle v1="0" v2="3" v3="2"/>
<triangle v1="1" v2="2" v3="3"/></triangles></mesh></object></resources>
<build><item objectid="1" transform="1 0 0 0 1 0 0 0 1 50 0 0"/></build></model>)"}});
}

TEST(AssimpRead, ThreeMfUnitAppliedMillimetresWhenAbsent) {
  TemporaryDirectory folder;
  const std::string path = folder.file("tetrahedron.3mf");
  write3mf(path, R"( unit="centimeter")");
  MeshFileUnits units;
  TriangleMesh mesh = readMesh(path, &units);
  Points expected(4, 3);
  expected << 0.5, 0, 0, 1.5, 0, 0, 0.5, 1, 0, 0.5, 0, 1;
  EXPECT_LT((mesh.vertices - expected).cwiseAbs().maxCoeff(), 1e-9) << mesh.vertices;
  EXPECT_EQ(mesh.numFaces(), 4);
  EXPECT_EQ(units.metres_per_unit, 0.01);
  EXPECT_EQ(units.description, "3MF unit centimeter: 1 unit = 0.01 m, scaled to metres");

  write3mf(path, "");
  mesh = readMesh(path, &units);
  EXPECT_LT((mesh.vertices - expected / 10).cwiseAbs().maxCoeff(), 1e-9) << mesh.vertices;
  EXPECT_EQ(units.description, "3MF unit millimeter: 1 unit = 0.001 m, scaled to metres");

  write3mf(path, R"( unit='parsec')");
  EXPECT_EQ(errorMessage([&] { readMesh(path); }),
            path + ": 3MF unit 'parsec' is not micron, millimeter, centimeter, inch, foot or meter");
}

TEST(AssimpRead, MalformedFilesAreRefusedNamingTheFile) {
  TemporaryDirectory folder;
  const std::string stl = binaryStl();
  const std::map<std::string, std::string> files = {
      {"truncated.stl", stl.substr(0, stl.size() - 30)},
      {"garbage.glb", "glTF\x02\0\0\0garbage"},
      {"broken.gltf", R"({"asset": {"version": "2.0"}, "meshes": [)"},
      {"garbage.fbx", "Kaydara FBX Binary  \0\x1a\0garbage"},
      {"empty.dae", "<COLLADA"},
  };
  for (const auto& [name, contents] : files) {
    const std::string path = folder.file(name);
    writeFileBytes(path, contents);
    EXPECT_THAT(errorMessage([&] { readMesh(path); }), StartsWith("cannot read '" + path + "': ")) << name;
  }
}

TEST(AssimpRead, UnknownExtensionsNameTheAssimpFormatsAndAssimpFormatsAreNotWritten) {
  TemporaryDirectory folder;
  const std::string path = folder.file("scan.abc");
  writeFileBytes(path, "x");
  EXPECT_EQ(
      errorMessage([&] { readMesh(path); }),
      "cannot read a mesh from '" + path +
          "': unknown extension '.abc' (expected .ply .obj .off, or a format Assimp reads such as .stl .gltf .glb "
          ".fbx .3mf .dae)");
  const std::string stl = folder.file("out.stl");
  EXPECT_EQ(errorMessage([&] { writeMesh(testing::sampleMesh(), stl); }),
            "cannot write a mesh to '" + stl +
                "': unknown extension '.stl' (expected .ply .obj .off); .stl files are read, "
                "not written");
}

}  // namespace
}  // namespace humanfit
