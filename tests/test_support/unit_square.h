#pragma once
// Two triangles covering the unit square [0, 1]^2 in the plane z = 0.

#include "humanfit/core/mesh.h"

namespace humanfit::testing {

inline TriangleMesh unitSquare() {
  TriangleMesh mesh;
  mesh.vertices.resize(4, 3);
  mesh.vertices << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  mesh.faces.resize(2, 3);
  mesh.faces << 0, 1, 2, 0, 2, 3;
  return mesh;
}

}  // namespace humanfit::testing
