#include "humanfit/core/shape_distance.h"

#include <cmath>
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
  for (Eigen::Index i = 0; i < points.rows(); ++i) distances[i] = std::sqrt(hits[static_cast<std::size_t>(i)].squared_distance);
  return distances;
}

Eigen::VectorXd distancesToCloud(const Points& points, const TriangleMesh& shape, double plane_radius) {
  const KdTree tree(shape.vertices);
  const bool planes = shape.normals.rows() == shape.vertices.rows() && plane_radius > 0.0;
  Eigen::VectorXd distances(points.rows());
  parallelFor(static_cast<int>(points.rows()), 2048, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const Eigen::Vector3d point = points.row(i).transpose();
      double squared = 0.0;
      const int nearest = tree.nearest(point, &squared);
      if (planes && squared < plane_radius * plane_radius) {
        distances[i] = std::abs((point - shape.vertices.row(nearest).transpose()).dot(shape.normals.row(nearest).transpose()));
      } else {
        distances[i] = std::sqrt(squared);
      }
    }
  });
  return distances;
}

}  // namespace

Eigen::VectorXd distancesToShape(const Points& points, const TriangleMesh& shape, const ShapeDistanceOptions& options) {
  if (shape.numVertices() == 0) throw Error("distances to a shape: the shape has no vertices");
  if (shape.numFaces() > 0) return distancesToSurface(points, shape);
  return distancesToCloud(points, shape, options.plane_radius);
}

}  // namespace humanfit
