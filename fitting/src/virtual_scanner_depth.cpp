// Depth views for the virtual scanner: pinhole cameras on a horizontal ring, one ray per
// pixel centre, nearest hit by MeshRayCaster.
#include <Eigen/Geometry>
#include <cmath>

#include "humanfit/core/error.h"
#include "humanfit/core/ray_cast.h"
#include "virtual_scanner_internal.h"

namespace humanfit::virtual_scanner {
namespace {

double radians(double degrees) { return degrees * M_PI / 180.0; }

// Unit ray directions of every pixel centre, row-major from the top-left pixel, for a
// camera at `position` looking at `target` with +Y as the up direction.
Points pixelRays(const Eigen::Vector3d& position, const Eigen::Vector3d& target, const VirtualScanOptions& options) {
  const Eigen::Vector3d forward = (target - position).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitY()).normalized();
  const Eigen::Vector3d up = right.cross(forward);
  const int width = options.image_width;
  const int height = options.image_height;
  const double half_height = std::tan(0.5 * radians(options.vertical_field_of_view_degrees));
  const double half_width = half_height * width / height;  // square pixels
  Points rays(static_cast<Eigen::Index>(width) * height, 3);
  for (int row = 0; row < height; ++row) {
    const double y = half_height * (1.0 - 2.0 * (row + 0.5) / height);
    for (int column = 0; column < width; ++column) {
      const double x = half_width * (2.0 * (column + 0.5) / width - 1.0);
      rays.row(static_cast<Eigen::Index>(row) * width + column) =
          (forward + x * right + y * up).normalized().transpose();
    }
  }
  return rays;
}

Eigen::Vector3d boxCentre(const SurfaceGeometry& geometry) { return 0.5 * (geometry.lower + geometry.upper); }

}  // namespace

Points depthViewPositions(const SurfaceGeometry& geometry, const VirtualScanOptions& options) {
  const int num_views = options.partial ? 1 : options.num_views;
  const Eigen::Vector3d centre = boxCentre(geometry);
  const double height = geometry.lower.y() + options.camera_height_fraction * (geometry.upper.y() - geometry.lower.y());
  Points positions(num_views, 3);
  for (int v = 0; v < num_views; ++v) {
    // Azimuth about +Y, zero in front of the body (+Z).
    const double azimuth = radians(options.first_view_azimuth_degrees) + 2.0 * M_PI * v / num_views;
    positions.row(v) << centre.x() + options.camera_distance * std::sin(azimuth), height,
        centre.z() + options.camera_distance * std::cos(azimuth);
  }
  return positions;
}

SourcePoints castDepthViews(const TriangleMesh& surface, const SurfaceGeometry& geometry, const Points& view_positions,
                            const VirtualScanOptions& options) {
  const MeshRayCaster caster(surface);
  const double min_cosine = std::cos(radians(options.max_incidence_degrees));
  SourcePoints hits;
  std::vector<RayHit> view_hits;
  for (int v = 0; v < view_positions.rows(); ++v) {
    const Eigen::Vector3d position = view_positions.row(v).transpose();
    if ((geometry.lower.array() <= position.array()).all() && (position.array() <= geometry.upper.array()).all()) {
      throw Error("virtual scanner: depth view " + std::to_string(v) +
                  " sits inside the surface's bounding box; increase camera_distance (now " +
                  std::to_string(options.camera_distance) + " m)");
    }
    const Points rays = pixelRays(position, boxCentre(geometry), options);
    const Points origins = position.transpose().replicate(rays.rows(), 1);
    caster.firstHitAll(origins, rays, view_hits);
    for (Eigen::Index r = 0; r < rays.rows(); ++r) {
      const RayHit& hit = view_hits[r];
      if (!hit.hit()) continue;
      const Eigen::Vector3d ray = rays.row(r).transpose();
      // Front-facing and not too oblique: cos(incidence) = n . (-ray). A back face seen
      // through an opening of the mesh, or a degenerate face (zero normal), is dropped.
      if (-geometry.face_normals.row(hit.face).dot(ray.transpose()) < std::max(min_cosine, 1e-12)) continue;
      hits.faces.push_back(hit.face);
      hits.barycentric.push_back(hit.barycentric);
      hits.directions.push_back(ray);
      hits.view_indices.push_back(v);
    }
  }
  if (hits.faces.empty()) {
    throw Error(
        "virtual scanner: no depth view sees the surface; check camera_distance, camera_height_fraction and "
        "vertical_field_of_view_degrees");
  }
  return hits;
}

}  // namespace humanfit::virtual_scanner
