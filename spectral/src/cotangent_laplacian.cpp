#include "humanfit/spectral/cotangent_laplacian.h"

#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

#include "humanfit/core/error.h"
#include "humanfit/core/mesh_area.h"
#include "humanfit/core/mesh_checks.h"

namespace humanfit {
namespace {

Eigen::Vector3d corner(const TriangleMesh& mesh, int face, int c) {
  return mesh.vertices.row(mesh.faces(face, c)).transpose();
}

}  // namespace

double triangleQuality(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const double squared_lengths = (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
  if (!(squared_lengths > 0)) return 0.0;
  return 4.0 * std::sqrt(3.0) * triangleArea(a, b, c) / squared_lengths;
}

SparseMatrix cotangentLaplacian(const TriangleMesh& mesh, const LaplacianOptions& options, LaplacianSummary* summary) {
  validateLaplacianOptions(options);
  requireValidMesh(mesh, "cotangentLaplacian: ");
  const int num_vertices = mesh.numVertices();
  LaplacianSummary local_summary;
  // Off-diagonal weights w_ij = (cot a + cot b) / 2, accumulated per edge (i < j).
  std::vector<Eigen::Triplet<double>> weights;
  weights.reserve(3 * mesh.numFaces());
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const Eigen::Vector3d p[3] = {corner(mesh, f, 0), corner(mesh, f, 1), corner(mesh, f, 2)};
    if (triangleQuality(p[0], p[1], p[2]) < options.minimum_face_quality) {
      ++local_summary.skipped_faces;
      continue;
    }
    const double twice_area = (p[1] - p[0]).cross(p[2] - p[0]).norm();
    for (int c = 0; c < 3; ++c) {
      // The angle at corner c is opposite the edge (c+1, c+2): cot = dot / |cross| = dot / (2A).
      const Eigen::Vector3d u = p[(c + 1) % 3] - p[c];
      const Eigen::Vector3d w = p[(c + 2) % 3] - p[c];
      const double cotangent = u.dot(w) / twice_area;
      int i = mesh.faces(f, (c + 1) % 3);
      int j = mesh.faces(f, (c + 2) % 3);
      if (i > j) std::swap(i, j);
      weights.emplace_back(i, j, 0.5 * cotangent);
    }
  }
  SparseMatrix upper(num_vertices, num_vertices);
  upper.setFromTriplets(weights.begin(), weights.end());  // sums duplicates (shared edges)
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(4 * upper.nonZeros() + num_vertices);
  Eigen::VectorXd diagonal = Eigen::VectorXd::Zero(num_vertices);
  for (int column = 0; column < upper.outerSize(); ++column) {
    for (SparseMatrix::InnerIterator it(upper, column); it; ++it) {
      double weight = it.value();
      if (weight < 0) {
        ++local_summary.negative_weight_edges;
        if (options.clamp_negative_weights) {
          ++local_summary.clamped_edges;
          weight = 0;
        }
      }
      if (weight == 0) continue;
      const int i = static_cast<int>(it.row());
      const int j = column;
      entries.emplace_back(i, j, -weight);
      entries.emplace_back(j, i, -weight);
      diagonal[i] += weight;
      diagonal[j] += weight;
    }
  }
  for (int v = 0; v < num_vertices; ++v) entries.emplace_back(v, v, diagonal[v]);
  SparseMatrix laplacian(num_vertices, num_vertices);
  laplacian.setFromTriplets(entries.begin(), entries.end());
  laplacian.makeCompressed();
  if (summary != nullptr) *summary = local_summary;
  return laplacian;
}

SparseMatrix massMatrix(const TriangleMesh& mesh, MassType type, const LaplacianOptions& options) {
  validateLaplacianOptions(options);
  requireValidMesh(mesh, "massMatrix: ");
  const int num_vertices = mesh.numVertices();
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve((type == MassType::Full ? 9 : 3) * mesh.numFaces());
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const Eigen::Vector3d p[3] = {corner(mesh, f, 0), corner(mesh, f, 1), corner(mesh, f, 2)};
    if (triangleQuality(p[0], p[1], p[2]) < options.minimum_face_quality) continue;
    const double area = triangleArea(p[0], p[1], p[2]);
    switch (type) {
      case MassType::Barycentric:
        for (int c = 0; c < 3; ++c) entries.emplace_back(mesh.faces(f, c), mesh.faces(f, c), area / 3.0);
        break;
      case MassType::Full:
        for (int a = 0; a < 3; ++a) {
          for (int b = 0; b < 3; ++b) {
            entries.emplace_back(mesh.faces(f, a), mesh.faces(f, b), area * (a == b ? 2.0 : 1.0) / 12.0);
          }
        }
        break;
      case MassType::Voronoi: {
        // Meyer et al. 2003, fig. 4: the Voronoi area for non-obtuse triangles,
        // otherwise half the area to the obtuse corner and a quarter to each other corner.
        double dots[3];
        for (int c = 0; c < 3; ++c) dots[c] = (p[(c + 1) % 3] - p[c]).dot(p[(c + 2) % 3] - p[c]);
        int obtuse = -1;
        for (int c = 0; c < 3; ++c) {
          if (dots[c] < 0) obtuse = c;
        }
        for (int c = 0; c < 3; ++c) {
          double share;
          if (obtuse >= 0) {
            share = (c == obtuse) ? area / 2.0 : area / 4.0;
          } else {
            // (|pr|^2 cot q + |pq|^2 cot r) / 8, with q, r the other two corners.
            const int q = (c + 1) % 3;
            const int r = (c + 2) % 3;
            const double cot_q = dots[q] / (2.0 * area);
            const double cot_r = dots[r] / (2.0 * area);
            share = ((p[r] - p[c]).squaredNorm() * cot_q + (p[q] - p[c]).squaredNorm() * cot_r) / 8.0;
          }
          entries.emplace_back(mesh.faces(f, c), mesh.faces(f, c), share);
        }
        break;
      }
    }
  }
  SparseMatrix mass(num_vertices, num_vertices);
  mass.setFromTriplets(entries.begin(), entries.end());
  mass.makeCompressed();
  return mass;
}

}  // namespace humanfit
