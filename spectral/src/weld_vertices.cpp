#include "humanfit/spectral/weld_vertices.h"

#include <cmath>
#include <string>
#include <vector>

#include "humanfit/core/error.h"
#include "humanfit/core/mesh_checks.h"
#include "humanfit/core/kd_tree.h"

namespace humanfit {

WeldResult weldDuplicateVertices(const TriangleMesh& mesh, double tolerance) {
  if (!(tolerance >= 0) || !std::isfinite(tolerance)) {
    throw Error("weldDuplicateVertices: tolerance must be finite and >= 0, got " + std::to_string(tolerance));
  }
  requireFaceIndicesInRange(mesh.faces, mesh.numVertices(), "weldDuplicateVertices: ");
  const int num_vertices = mesh.numVertices();
  WeldResult result;
  result.welded_index = Eigen::VectorXi::Constant(num_vertices, -1);
  if (num_vertices == 0) return result;
  const KdTree tree(mesh.vertices);
  std::vector<int> representative(num_vertices, -1);
  std::vector<int> kept;
  std::vector<int> indices;
  std::vector<double> distances;
  for (int v = 0; v < num_vertices; ++v) {
    if (representative[v] >= 0) continue;
    representative[v] = v;
    result.welded_index[v] = static_cast<int>(kept.size());
    kept.push_back(v);
    if (tolerance > 0) {
      tree.radiusSearch(mesh.vertices.row(v).transpose(), tolerance, indices, distances);
    } else {
      // Exact duplicates: the 16 nearest are enough for any sane mesh.
      tree.kNearest(mesh.vertices.row(v).transpose(), 16, indices, distances);
      std::vector<int> exact;
      for (std::size_t n = 0; n < indices.size(); ++n) {
        if (distances[n] == 0) exact.push_back(indices[n]);
      }
      indices = exact;
    }
    for (int other : indices) {
      if (representative[other] < 0) {
        representative[other] = v;
        result.welded_index[other] = result.welded_index[v];
      }
    }
  }
  const int num_kept = static_cast<int>(kept.size());
  result.merged_vertices = num_vertices - num_kept;
  result.mesh.vertices.resize(num_kept, 3);
  if (mesh.hasNormals()) result.mesh.normals.resize(num_kept, 3);
  if (mesh.hasColors()) result.mesh.colors.resize(num_kept, 3);
  for (int k = 0; k < num_kept; ++k) {
    result.mesh.vertices.row(k) = mesh.vertices.row(kept[k]);
    if (mesh.hasNormals()) result.mesh.normals.row(k) = mesh.normals.row(kept[k]);
    if (mesh.hasColors()) result.mesh.colors.row(k) = mesh.colors.row(kept[k]);
  }
  std::vector<Eigen::Vector3i> faces;
  faces.reserve(mesh.numFaces());
  for (int f = 0; f < mesh.numFaces(); ++f) {
    Eigen::Vector3i face;
    for (int c = 0; c < 3; ++c) {
      face[c] = result.welded_index[mesh.faces(f, c)];
    }
    if (face[0] == face[1] || face[1] == face[2] || face[2] == face[0]) {
      ++result.dropped_faces;
      continue;
    }
    faces.push_back(face);
  }
  result.mesh.faces.resize(static_cast<int>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) result.mesh.faces.row(f) = faces[f].transpose();
  return result;
}

}  // namespace humanfit
