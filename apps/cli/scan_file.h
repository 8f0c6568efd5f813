#pragma once
// Reading the scan or mesh a command takes, in every format humanfit reads, and the list of
// those formats for --help texts.

#include <string>

#include "humanfit/core/mesh.h"

namespace humanfit::cli {

// The formats a scan or mesh may be read from, for --help texts.
inline const char* const kReadFormats =
    ".ply, .obj, .off, .xyz (points), or through Assimp .stl, .gltf, .glb, .fbx, .3mf, .dae and the other formats it "
    "reads";

// Reads `path` once: its vertices (with normals, colours, PLY scalars when present) and, in
// `faces`, its triangles (none for a point cloud). For a file read through Assimp, prints
// "<path>: <how its units were taken>" on a line of its own.
PointCloud readScanFile(const std::string& path, Triangles& faces);

// The same as a mesh; refuses a file without faces with "<path>: has no faces; <reason>".
TriangleMesh readScanMesh(const std::string& path, const std::string& reason);

}  // namespace humanfit::cli
