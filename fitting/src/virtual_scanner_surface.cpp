// Surface geometry and uniform surface sampling for the virtual scanner.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "humanfit/core/error.h"
#include "humanfit/core/mesh_checks.h"
#include "virtual_scanner_internal.h"

namespace humanfit::virtual_scanner {

Random stageRandom(uint64_t seed, int stage) {
  std::seed_seq sequence{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32), static_cast<uint32_t>(stage)};
  return Random(sequence);
}

SurfaceGeometry surfaceGeometry(const TriangleMesh& surface) {
  if (surface.numFaces() == 0 || surface.numVertices() == 0) {
    throw Error("virtual scanner: the surface is empty (" + std::to_string(surface.numVertices()) + " vertices, " +
                std::to_string(surface.numFaces()) + " faces)");
  }
  requireValidMesh(surface, "virtual scanner: surface ");
  SurfaceGeometry geometry;
  geometry.face_normals.setZero(surface.numFaces(), 3);
  geometry.cumulative_area.resize(surface.numFaces());
  geometry.lower.setConstant(std::numeric_limits<double>::infinity());
  geometry.upper.setConstant(-std::numeric_limits<double>::infinity());
  double total = 0.0;
  for (int f = 0; f < surface.numFaces(); ++f) {
    Eigen::Vector3d corners[3];
    for (int k = 0; k < 3; ++k) {
      corners[k] = surface.vertices.row(surface.faces(f, k)).transpose();
      geometry.lower = geometry.lower.cwiseMin(corners[k]);
      geometry.upper = geometry.upper.cwiseMax(corners[k]);
    }
    const Eigen::Vector3d cross = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
    const double norm = cross.norm();
    if (norm > 0.0) geometry.face_normals.row(f) = (cross / norm).transpose();
    total += 0.5 * norm;
    geometry.cumulative_area[f] = total;
  }
  if (!(total > 0.0)) throw Error("virtual scanner: the surface has zero area (every face is degenerate)");
  return geometry;
}

Eigen::Vector3d barycentricPoint(const TriangleMesh& surface, int face, const Eigen::Vector3d& barycentric) {
  return barycentric[0] * surface.vertices.row(surface.faces(face, 0)).transpose() +
         barycentric[1] * surface.vertices.row(surface.faces(face, 1)).transpose() +
         barycentric[2] * surface.vertices.row(surface.faces(face, 2)).transpose();
}

SourcePoints sampleSurface(const TriangleMesh& surface, const SurfaceGeometry& geometry, int count, Random& random) {
  const Eigen::VectorXd& cumulative = geometry.cumulative_area;
  const double total = cumulative[cumulative.size() - 1];
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  SourcePoints samples;
  samples.faces.reserve(count);
  samples.barycentric.reserve(count);
  samples.directions.reserve(count);
  for (int i = 0; i < count; ++i) {
    // The first face whose cumulative area exceeds u * total (never a zero-area face).
    const double target = uniform(random) * total;
    const double* found = std::upper_bound(cumulative.data(), cumulative.data() + cumulative.size(), target);
    const int face = std::min(static_cast<int>(found - cumulative.data()), static_cast<int>(cumulative.size()) - 1);
    const double root = std::sqrt(uniform(random));
    const double r2 = uniform(random);
    samples.faces.push_back(face);
    samples.barycentric.emplace_back(1.0 - root, root * (1.0 - r2), root * r2);
    samples.directions.push_back(geometry.face_normals.row(face).transpose());
  }
  return samples;
}

}  // namespace humanfit::virtual_scanner
