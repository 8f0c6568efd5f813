// Closest-point correspondences in both directions, with normal compatibility.
#include "humanfit/fitting/fit_correspondences.h"

#include <Eigen/Geometry>

namespace humanfit {

std::vector<Correspondence> scanToModelCorrespondences(const MeshClosestPoint& model_surface, const Points& vertices,
                                                       const Triangles& faces, const Points& scan,
                                                       const Points& scan_normals, double cos_threshold) {
  std::vector<SurfacePoint> closest;
  model_surface.closestAll(scan, closest);
  const Points normals = faceNormals(vertices, faces);
  std::vector<Correspondence> pairs;
  pairs.reserve(closest.size());
  for (size_t i = 0; i < closest.size(); ++i) {
    const int face = closest[i].face;
    const Eigen::Vector3d normal = normals.row(face).transpose();
    if (scan_normals.rows() > 0 && normal.dot(scan_normals.row(i).transpose()) < cos_threshold) continue;
    Correspondence pair;
    pair.model_point.num_corners = 3;
    for (int c = 0; c < 3; ++c) {
      pair.model_point.vertices[c] = faces(face, c);
      pair.model_point.weights[c] = closest[i].barycentric[c];
    }
    pair.scan_index = static_cast<int>(i);
    pair.normal = normal;
    pair.squared_distance = closest[i].squared_distance;
    pairs.push_back(pair);
  }
  return pairs;
}

std::vector<Correspondence> modelToScanCorrespondences(const Points& vertices, const Triangles& faces,
                                                       const std::vector<int>& model_vertices, const KdTree& scan_tree,
                                                       const Points& scan_normals, double cos_threshold) {
  const int count = static_cast<int>(model_vertices.size());
  Points queries(count, 3);
  for (int n = 0; n < count; ++n) queries.row(n) = vertices.row(model_vertices[n]);
  Eigen::VectorXd squared_distances;
  const Eigen::VectorXi nearest = scan_tree.nearestIndices(queries, &squared_distances);
  const bool has_normals = scan_normals.rows() > 0;
  const Points normals = has_normals ? vertexNormals(vertices, faces) : Points();
  std::vector<Correspondence> pairs;
  pairs.reserve(count);
  for (int n = 0; n < count; ++n) {
    const int vertex = model_vertices[n];
    Correspondence pair;
    pair.model_point.num_corners = 1;
    pair.model_point.vertices[0] = vertex;
    pair.scan_index = nearest[n];
    pair.squared_distance = squared_distances[n];
    if (has_normals) {
      pair.normal = scan_normals.row(nearest[n]).transpose();
      if (normals.row(vertex).dot(pair.normal.transpose()) < cos_threshold) continue;
    }
    pairs.push_back(pair);
  }
  return pairs;
}

}  // namespace humanfit
