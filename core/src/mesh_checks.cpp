#include "humanfit/core/mesh_checks.h"

#include "humanfit/core/error.h"

#include <sstream>

namespace humanfit {

void requireFiniteRows(const Points& rows, const std::string& context, const std::string& element,
                       const std::string& quantity) {
  if (rows.allFinite()) return;
  for (Eigen::Index row = 0; row < rows.rows(); ++row) {
    if (rows.row(row).allFinite()) continue;
    std::ostringstream coordinates;
    coordinates << rows(row, 0) << ", " << rows(row, 1) << ", " << rows(row, 2);
    throw Error(context + element + " " + std::to_string(row) + " has a non-finite " + quantity + " (" +
                coordinates.str() + ")");
  }
}

void requireFaceIndicesInRange(const Triangles& faces, Eigen::Index num_vertices, const std::string& context) {
  for (Eigen::Index face = 0; face < faces.rows(); ++face) {
    for (int corner = 0; corner < 3; ++corner) {
      const int vertex = faces(face, corner);
      if (vertex < 0 || vertex >= num_vertices) {
        throw Error(context + "face " + std::to_string(face) + " refers to vertex " + std::to_string(vertex) +
                    " but there are " + std::to_string(num_vertices) + " vertices");
      }
    }
  }
}

void requireValidMesh(const TriangleMesh& mesh, const std::string& context) {
  requireFiniteRows(mesh.vertices, context);
  requireFaceIndicesInRange(mesh.faces, mesh.vertices.rows(), context);
}

}  // namespace humanfit
