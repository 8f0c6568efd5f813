#include "humanfit/core/mesh_area.h"

#include <Eigen/Geometry>

namespace humanfit {

double triangleArea(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return 0.5 * (b - a).cross(c - a).norm();
}

double surfaceArea(const TriangleMesh& mesh) {
  double area = 0.0;
  for (int f = 0; f < mesh.numFaces(); ++f) {
    area += triangleArea(mesh.vertices.row(mesh.faces(f, 0)), mesh.vertices.row(mesh.faces(f, 1)),
                         mesh.vertices.row(mesh.faces(f, 2)));
  }
  return area;
}

}  // namespace humanfit
