#include "scan_file.h"

#include <iostream>

#include "humanfit/core/error.h"
#include "humanfit/core/mesh_io.h"

namespace humanfit::cli {

PointCloud readScanFile(const std::string& path, Triangles& faces) {
  MeshFileUnits units;
  PointCloud cloud = readPointCloud(path, faces, &units);
  // One write, so that lines of scans read at once (register --jobs) do not interleave.
  if (!units.description.empty()) std::cout << path + ": " + units.description + "\n" << std::flush;
  return cloud;
}

TriangleMesh readScanMesh(const std::string& path, const std::string& reason) {
  TriangleMesh mesh;
  PointCloud cloud = readScanFile(path, mesh.faces);
  if (mesh.numFaces() == 0) throw Error(path + ": has no faces; " + reason);
  mesh.vertices = std::move(cloud.points);
  mesh.normals = std::move(cloud.normals);
  mesh.colors = std::move(cloud.colors);
  return mesh;
}

}  // namespace humanfit::cli
