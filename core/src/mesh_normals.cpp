#include "humanfit/core/mesh_normals.h"

#include <Eigen/Geometry>

namespace humanfit {

Points faceNormals(const Points& vertices, const Triangles& faces) {
  Points normals(faces.rows(), 3);
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const Eigen::Vector3d a = vertices.row(faces(f, 0)), b = vertices.row(faces(f, 1)), c = vertices.row(faces(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double length = n.norm();
    normals.row(f) = length > 0.0 ? Eigen::RowVector3d((n / length).transpose()) : Eigen::RowVector3d::Zero();
  }
  return normals;
}

Points vertexNormals(const Points& vertices, const Triangles& faces) {
  Points normals = Points::Zero(vertices.rows(), 3);
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const Eigen::Vector3d a = vertices.row(faces(f, 0)), b = vertices.row(faces(f, 1)), c = vertices.row(faces(f, 2));
    const Eigen::RowVector3d area_normal = (b - a).cross(c - a).transpose();  // twice the area
    for (int corner = 0; corner < 3; ++corner) normals.row(faces(f, corner)) += area_normal;
  }
  for (Eigen::Index v = 0; v < normals.rows(); ++v) {
    const double length = normals.row(v).norm();
    if (length > 0.0) normals.row(v) /= length;
  }
  return normals;
}

}  // namespace humanfit
