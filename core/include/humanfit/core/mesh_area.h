#pragma once
// Areas of triangles and meshes, in square metres.

#include <humanfit/core/mesh.h>

namespace humanfit {

// Area |(b - a) x (c - a)| / 2 of the triangle a, b, c.
double triangleArea(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

// Total area of a mesh's faces (its face indices must be valid: see mesh_checks.h).
double surfaceArea(const TriangleMesh& mesh);

}  // namespace humanfit
