#include "humanfit/core/shape_distance.h"

#include <cmath>
#include <string>
#include <vector>

#include "humanfit/core/closest_point.h"
#include "humanfit/core/error.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/core/parallel_for.h"

namespace humanfit {
namespace {

Eigen::VectorXd distancesToSurface(const Points& points, const TriangleMesh& shape) {
  const MeshClosestPoint surface(shape);
  std::vector<SurfacePoint> hits;
  surface.closestAll(points, hits);
  Eigen::VectorXd distances(points.rows());
  for (std::size_t i = 0; i < hits.size(); ++i)
    distances[static_cast<Eigen::Index>(i)] = std::sqrt(hits[i].squared_distance);
  return distances;
}

Eigen::VectorXd distancesToCloud(const Points& points, const TriangleMesh& shape, double plane_radius,
                                 const Points& point_normals) {
  const KdTree tree(shape.vertices);
  const bool cloud_normals = shape.normals.rows() == shape.vertices.rows();
  const bool planes = plane_radius > 0.0 && (cloud_normals || point_normals.rows() == points.rows());
  Eigen::VectorXd distances(points.rows());
  parallelFor(static_cast<int>(points.rows()), 2048, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const Eigen::Vector3d point = points.row(i).transpose();
      double squared = 0.0;
      const int nearest = tree.nearest(point, &squared);
      if (planes && squared < plane_radius * plane_radius) {
        const Eigen::Vector3d normal =
            cloud_normals ? shape.normals.row(nearest).transpose() : point_normals.row(i).transpose();
        distances[i] = std::abs((point - shape.vertices.row(nearest).transpose()).dot(normal));
      } else {
        distances[i] = std::sqrt(squared);
      }
    }
  });
  return distances;
}

}  // namespace

Eigen::VectorXd distancesToShape(const Points& points, const TriangleMesh& shape, const ShapeDistanceOptions& options,
                                 const Points& point_normals) {
  if (shape.numVertices() == 0) throw Error("distances to a shape: the shape has no vertices");
  if (point_normals.rows() > 0 && point_normals.rows() != points.rows()) {
    throw Error("distances to a shape: " + std::to_string(point_normals.rows()) + " normals for " +
                std::to_string(points.rows()) + " points");
  }
  if (shape.numFaces() > 0) return distancesToSurface(points, shape);
  return distancesToCloud(points, shape, options.plane_radius, point_normals);
}

}  // namespace humanfit
