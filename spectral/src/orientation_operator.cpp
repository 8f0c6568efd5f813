#include "humanfit/spectral/orientation_operator.h"

#include <Eigen/Geometry>
#include <string>

#include "humanfit/core/error.h"
#include "humanfit/core/mesh_checks.h"
#include "humanfit/core/mesh_normals.h"
#include "humanfit/spectral/descriptors.h"
#include "humanfit/spectral/spectral_shape.h"

namespace humanfit {

TriangleGradients::TriangleGradients(const Points& vertices, const Triangles& faces,
                                     const Eigen::VectorXd& face_weights, const Points& normals)
    : num_vertices_(static_cast<int>(vertices.rows())) {
  if (face_weights.size() != faces.rows() || normals.rows() != vertices.rows()) {
    throw Error("TriangleGradients: " + std::to_string(faces.rows()) + " faces with " +
                std::to_string(face_weights.size()) + " weights, " + std::to_string(vertices.rows()) +
                " vertices with " + std::to_string(normals.rows()) + " normals; the counts must agree");
  }
  corners_.resize(faces.rows(), 3);
  normals_.resize(faces.rows(), 3);
  areas_.resize(faces.rows());
  gradients_.resize(faces.rows(), 9);
  int kept = 0;
  requireFaceIndicesInRange(faces, num_vertices_, "TriangleGradients: ");
  for (int f = 0; f < faces.rows(); ++f) {
    const Eigen::Vector3d a = vertices.row(faces(f, 0)), b = vertices.row(faces(f, 1)), c = vertices.row(faces(f, 2));
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    const double twice_area = cross.norm();
    if (!(twice_area > 0)) continue;
    const Eigen::Vector3d unit = cross / twice_area;
    // Hat gradient of a corner: the winding normal crossed with the opposite edge (taken in
    // winding order), over twice the area.
    const Eigen::Vector3d opposite[3] = {c - b, a - c, b - a};
    for (int corner = 0; corner < 3; ++corner) {
      gradients_.row(kept).segment<3>(3 * corner) = unit.cross(opposite[corner]) / twice_area;
    }
    const Eigen::Vector3d corner_normals =
        normals.row(faces(f, 0)) + normals.row(faces(f, 1)) + normals.row(faces(f, 2));
    normals_.row(kept) = unit.dot(corner_normals) >= 0 ? unit : -unit;
    areas_[kept] = 0.5 * twice_area * face_weights[f];
    corners_.row(kept) = faces.row(f);
    ++kept;
  }
  corners_.conservativeResize(kept, 3);
  normals_.conservativeResize(kept, 3);
  areas_.conservativeResize(kept);
  gradients_.conservativeResize(kept, 9);
}

Eigen::MatrixXd TriangleGradients::orientationOperator(const Eigen::MatrixXd& eigenvectors,
                                                       const Eigen::VectorXd& function) const {
  return orientationOperators(eigenvectors, function).front();
}

// O = sum over triangles of (area times phi_i's corner mean) <n x grad f, grad phi_j>, where
// grad phi_j = sum_c phi_j(c) grad hat_c, so the second factor is sum_c s_c phi_j(c) with
// s_c = <n x grad f, grad hat_c>: O = means along^T, two k by #triangles matrices.
std::vector<Eigen::MatrixXd> TriangleGradients::orientationOperators(const Eigen::MatrixXd& eigenvectors,
                                                                     const Eigen::MatrixXd& functions) const {
  if (eigenvectors.rows() != num_vertices_ || functions.rows() != num_vertices_) {
    throw Error("orientationOperator: a basis of " + std::to_string(eigenvectors.rows()) + " rows and functions of " +
                std::to_string(functions.rows()) + " values for " + std::to_string(num_vertices_) + " vertices");
  }
  const Eigen::MatrixXd by_vertex = eigenvectors.transpose();  // k by #V: a vertex's values contiguous
  const Eigen::Index k = eigenvectors.cols(), count = corners_.rows();
  Eigen::MatrixXd means(k, count);
  for (int t = 0; t < count; ++t) {
    means.col(t) =
        areas_[t] / 3 * (by_vertex.col(corners_(t, 0)) + by_vertex.col(corners_(t, 1)) + by_vertex.col(corners_(t, 2)));
  }
  std::vector<Eigen::MatrixXd> operators;
  Eigen::MatrixXd along(k, count);
  for (Eigen::Index f = 0; f < functions.cols(); ++f) {
    for (int t = 0; t < count; ++t) {
      Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
      for (int c = 0; c < 3; ++c)
        gradient += functions(corners_(t, c), f) * gradients_.row(t).segment<3>(3 * c).transpose();
      const Eigen::Vector3d turned = normals_.row(t).transpose().cross(gradient);
      along.col(t) = turned.dot(gradients_.row(t).segment<3>(0)) * by_vertex.col(corners_(t, 0)) +
                     turned.dot(gradients_.row(t).segment<3>(3)) * by_vertex.col(corners_(t, 1)) +
                     turned.dot(gradients_.row(t).segment<3>(6)) * by_vertex.col(corners_(t, 2));
    }
    operators.push_back(means * along.transpose());
  }
  return operators;
}

TriangleGradients triangleGradients(SpectralShape& shape, const Points& normals) {
  if (shape.isPointCloud()) {
    const PointCloudOperators& operators = shape.pointCloudOperators();
    return TriangleGradients(shape.mesh().vertices, operators.triangles, operators.triangle_weights, normals);
  }
  return TriangleGradients(shape.mesh().vertices, shape.mesh().faces, Eigen::VectorXd::Ones(shape.mesh().faces.rows()),
                           normals);
}

Points outwardNormals(const SpectralShape& shape) {
  const TriangleMesh& mesh = shape.mesh();
  if (mesh.normals.rows() == mesh.numVertices()) return mesh.normals;
  if (shape.isPointCloud()) {
    throw Error(
        "the functional map's orientation term needs the point cloud's outward normals: give the cloud its "
        "normals (humanfit normals estimates them), or set functional_map.orientation_weight = 0");
  }
  return vertexNormals(mesh.vertices, mesh.faces);
}

std::vector<Eigen::MatrixXd> orientationOperators(const TriangleGradients& triangles,
                                                  const Eigen::MatrixXd& eigenvectors, const SparseMatrix& mass,
                                                  const Eigen::MatrixXd& functions) {
  return triangles.orientationOperators(eigenvectors, unitMassNormColumns(functions, mass));
}

}  // namespace humanfit
