#pragma once
// Private pieces of the virtual scanner (virtual_scanner.h), one per file:
// surface sampling, depth views, remeshing; the driver in virtual_scanner.cpp cuts holes,
// adds noise and outliers.

#include <Eigen/Core>
#include <random>
#include <vector>

#include "humanfit/core/mesh.h"
#include "humanfit/fitting/virtual_scanner.h"

namespace humanfit::virtual_scanner {

using Random = std::mt19937_64;

// A generator for one stage of the scan, so that e.g. changing the noise does not move the
// samples: seeded by (seed, stage).
Random stageRandom(uint64_t seed, int stage);

// Per-face data of the scanned mesh.
struct SurfaceGeometry {
  Points face_normals;              // #F by 3, unit (zero for degenerate faces)
  Eigen::VectorXd cumulative_area;  // #F: area of faces 0..f
  Eigen::Vector3d lower, upper;     // bounding box of the vertices used by faces
};

// Throws humanfit::Error on an empty mesh, an index out of range or a non-finite vertex,
// or a mesh of zero area.
SurfaceGeometry surfaceGeometry(const TriangleMesh& surface);

// Surface points before noise, with what noise and outliers need.
struct SourcePoints {
  std::vector<int> faces;                    // source face per point
  std::vector<Eigen::Vector3d> barycentric;  // per point
  std::vector<Eigen::Vector3d> directions;   // unit noise direction per point
  std::vector<int> view_indices;             // DepthViews only
};

// The barycentric point of face f.
Eigen::Vector3d barycentricPoint(const TriangleMesh& surface, int face, const Eigen::Vector3d& barycentric);

// `count` points uniformly distributed by area (face by area, then the uniform
// barycentric coordinates of Osada et al. 2002, eq. 1); directions = face normals.
SourcePoints sampleSurface(const TriangleMesh& surface, const SurfaceGeometry& geometry, int count, Random& random);

// The camera centres of the depth views, #views by 3 (see VirtualScanOptions).
Points depthViewPositions(const SurfaceGeometry& geometry, const VirtualScanOptions& options);

// The front-facing hits of every pixel ray of every view, view by view in pixel order
// (rows top to bottom, columns left to right); directions = unit rays.
SourcePoints castDepthViews(const TriangleMesh& surface, const SurfaceGeometry& geometry, const Points& view_positions,
                            const VirtualScanOptions& options);

// A mesh of another connectivity on the surface (see virtual_scanner.h): per new vertex
// its source point, and the new triangles.
struct Remeshed {
  SourcePoints vertices;  // directions = source face normals
  Triangles faces;
};
Remeshed remeshSurface(const TriangleMesh& surface, const SurfaceGeometry& geometry, const VirtualScanOptions& options,
                       Random& random);

}  // namespace humanfit::virtual_scanner
