#pragma once
// Reading and writing triangle meshes and point clouds, chosen by file extension
// (case-insensitive):
//   .ply  ascii, binary_little_endian and binary_big_endian; vertex properties of any PLY
//         type. x,y,z required; nx,ny,nz (normals) and red,green,blue (colours: an integer
//         type holding 0..255, or float/double holding 0..1) optional; every other scalar
//         vertex property is kept as a named scalar (PointCloud::scalars). The `face`
//         element's `vertex_indices` (or `vertex_index`) list gives polygons, which are
//         fan-triangulated. Other elements and properties (edges, materials, lists) are
//         skipped. Values are read at the precision of the file: a binary float as that
//         float, an ascii value as the double its text denotes, whatever type it declares.
//   .obj  `v x y z [w]` or `v x y z r g b` (colours 0..1, or 0..255 when a value exceeds 1),
//         `vn`, and `f` with `a`, `a/b`, `a//c`, `a/b/c` corners, negative (relative)
//         indices; polygons fan-triangulated. Normals are kept when every vertex gets one
//         consistent normal from the `f` corners (or, without corner normals, when there is
//         one `vn` per `v`); otherwise they are dropped. Colours are kept when every `v` has
//         them. vt, g, o, s, usemtl, mtllib, l and other lines are ignored.
//   .off  OFF, NOFF (normals), COFF (colours r g b [a], 0..255 integers or 0..1 floats as
//         with .obj), CNOFF; `#` comments; faces "n i0 ... i(n-1) [face colour]",
//         polygons fan-triangulated.
//   .xyz  one point per line, "x y z" or "x y z nx ny nz" (the same for every line); `#`
//         comments and blank lines skipped.
//   any other extension Assimp reads (readable only; tested: .stl ascii and binary, .gltf,
//         .glb, .fbx ascii and binary, .3mf, .dae): through Assimp (assimp_io.cpp). The
//         meshes of the scene become one mesh in world coordinates (node transforms
//         applied; a mesh used by several nodes appears once per node), polygons
//         triangulated. Vertices at the same position are welded into one (FBX, glTF, STL
//         store a vertex per face corner); a welded vertex's normal is the normalised sum
//         of its copies' normals, its colour the first copy's. Normals and colours are kept
//         when every mesh has them. Coordinates are brought to metres, +Y up, where the
//         format states how: FBX UnitScaleFactor and axes, COLLADA <unit> and <up_axis>,
//         3MF's unit (millimetres when absent; its axes are kept); glTF is metres and +Y up
//         by definition; other formats state no unit (STL) and their coordinates are taken
//         as metres. MeshFileUnits says which applied. Points and lines are vertices of a
//         point cloud; in a file that also has triangles, the meshes without triangles are
//         left out.
// Files are read in chunks (never held whole in memory); binary PLY bodies are decoded with
// memcpy and byte swaps, text with std::from_chars.
// Every reader validates the file and throws humanfit::Error naming the file and the
// element (line, vertex or face index): unreadable file, unknown extension, bad header,
// truncated or extra data, unparsable number, face index out of range, face with fewer
// than 3 vertices, non-finite coordinate or normal, no vertices; for a format read through
// Assimp, its message after "cannot read '<path>': ". Vertex and face numbers in
// messages count from 0, except OBJ vertex and normal indices, quoted as written (from 1).
// Every writer validates its input first (finite coordinates and normals, face indices in
// range, consistent sizes) and writes atomically (humanfit/core/atomic_file.h), so nothing
// is created or replaced on error.

#include <string>

#include "humanfit/core/mesh.h"

namespace humanfit {

enum class PlyEncoding {
  BinaryLittleEndian,  // compact and fast; the default
  BinaryBigEndian,
  Ascii,  // human-readable
};

enum class PlyValueType {
  Float32,  // PLY `float`: about 7 significant digits (0.1 micrometre at 1 metre); the default
  Float64,  // PLY `double`: full double precision, twice the size
};

// How writeMesh and writePointCloud write a file.
struct MeshWriteOptions {
  // PLY only: body encoding.
  PlyEncoding ply_encoding = PlyEncoding::BinaryLittleEndian;
  // PLY only: the type of coordinates, normals and scalars. Float32 rounds each value to the
  // nearest float (in ascii too: the shortest text that reads back as that float); choose
  // Float64 to keep doubles exactly. .obj, .off and .xyz always write the shortest text
  // that reads back as the exact double.
  PlyValueType ply_value_type = PlyValueType::Float32;
  // Write normals and colours when the mesh or cloud has them (and the format holds them:
  // .xyz holds normals only, .obj colours as 0..1 values after the coordinates).
  bool write_normals = true;
  bool write_colors = true;
};

// How a reader brought a file's coordinates to metres.
struct MeshFileUnits {
  // The factor applied to the file's coordinates: 0.01 for an FBX file in centimetres
  // (UnitScaleFactor 1), 1 for glTF and for formats that state no unit.
  double metres_per_unit = 1;
  // For the user, on one line: what the file states and what was done ("FBX UnitScaleFactor
  // 2.54: 1 unit = 0.0254 m, scaled to metres; Z up turned to +Y up", "STL states no unit:
  // coordinates taken as metres"). Empty for .ply, .obj, .off and .xyz, which are metres by
  // this project's convention.
  std::string description;
};

// Reads a triangle mesh from .ply, .obj, .off or a format Assimp reads (see above). Polygons
// are triangulated; normals and colours are filled when the file has them (PLY scalar
// properties are dropped: read the file as a point cloud to get them). `units`, when given,
// receives how the coordinates were brought to metres.
// Throws humanfit::Error on any invalid input, and when the file has vertices but no faces
// ("has no faces; read it as a point cloud").
TriangleMesh readMesh(const std::string& path, MeshFileUnits* units = nullptr);

// Reads the vertices of a .ply, .xyz, .obj, .off or Assimp-read file as a point cloud, with
// normals, colours and (PLY) scalar properties when present; faces are validated like
// readMesh does but not returned.
PointCloud readPointCloud(const std::string& path);
// The same, reading the file once, and also returns its faces (triangulated) in `faces`:
// none for .xyz or a file that has no faces. `units` as for readMesh.
PointCloud readPointCloud(const std::string& path, Triangles& faces, MeshFileUnits* units = nullptr);

// True when the file (.ply, .obj, .off, Assimp formats; .xyz never) declares at least one
// face, so a program can choose between readMesh and readPointCloud. Reads only the PLY/OFF
// header; scans the lines of an OBJ up to its first `f`; reads a file of another format
// whole through Assimp (readPointCloud with `faces` reads it once instead). Throws
// humanfit::Error when the file is unreadable or its header invalid.
bool fileHasFaces(const std::string& path);

// Writes a triangle mesh to .ply, .obj or .off (no other format is written). The mesh needs at least one vertex and one
// face; normals and colours, when not empty, need one row per vertex.
void writeMesh(const TriangleMesh& mesh, const std::string& path, const MeshWriteOptions& options = {});

// Writes a point cloud to .ply (normals as nx,ny,nz, colours as uchar red,green,blue, each
// scalar as a float or double property named after it), .xyz (normals only), or .obj / .off
// (vertices only, no faces; scalars are not written). Scalar names must be single words
// that do not clash with x,y,z,nx,ny,nz,red,green,blue.
void writePointCloud(const PointCloud& cloud, const std::string& path, const MeshWriteOptions& options = {});

}  // namespace humanfit
