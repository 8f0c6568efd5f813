// The virtual scanner's driver: validate, take samples / views / remesh, cut holes, add
// noise and outliers, and keep the ground truth of every point.
#include "humanfit/fitting/virtual_scanner.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "humanfit/core/error.h"
#include "humanfit/core/kd_tree.h"
#include "virtual_scanner_internal.h"

namespace humanfit {
namespace {

using virtual_scanner::Random;
using virtual_scanner::SourcePoints;

// Stages of the scan, each with its own random generator (virtual_scanner::stageRandom).
enum Stage { kSamplingStage = 1, kHoleStage = 2, kNoiseStage = 3, kOutlierStage = 4 };

std::string number(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

void require(bool condition, const std::string& option, double value, const std::string& expected) {
  if (!condition) throw Error("VirtualScanOptions: " + option + " must be " + expected + ", got " + number(value));
}

// Keeps the points whose flag is set (and their faces' references, remapped).
void keepPoints(SourcePoints& points, const std::vector<char>& keep) {
  SourcePoints kept;
  for (size_t i = 0; i < keep.size(); ++i) {
    if (!keep[i]) continue;
    kept.faces.push_back(points.faces[i]);
    kept.barycentric.push_back(points.barycentric[i]);
    kept.directions.push_back(points.directions[i]);
    if (!points.view_indices.empty()) kept.view_indices.push_back(points.view_indices[i]);
  }
  points = std::move(kept);
}

// Removes the faces that use a removed vertex, then the vertices no face uses any more.
void keepMeshVertices(SourcePoints& vertices, Triangles& faces, std::vector<char> keep) {
  std::vector<int> kept_faces;
  std::vector<char> used(keep.size(), 0);
  for (int f = 0; f < faces.rows(); ++f) {
    if (keep[faces(f, 0)] && keep[faces(f, 1)] && keep[faces(f, 2)]) {
      kept_faces.push_back(f);
      for (int k = 0; k < 3; ++k) used[faces(f, k)] = 1;
    }
  }
  std::vector<int> new_index(keep.size(), -1);
  int count = 0;
  for (size_t v = 0; v < keep.size(); ++v) {
    if (used[v]) new_index[v] = count++;
  }
  Triangles remaining(static_cast<Eigen::Index>(kept_faces.size()), 3);
  for (size_t row = 0; row < kept_faces.size(); ++row) {
    for (int k = 0; k < 3; ++k) remaining(row, k) = new_index[faces(kept_faces[row], k)];
  }
  faces = std::move(remaining);
  keepPoints(vertices, used);
}

Eigen::Vector3d randomUnitVector(Random& random) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Vector3d vector;
  do {
    vector << normal(random), normal(random), normal(random);
  } while (vector.norm() < 1e-12);
  return vector.normalized();
}

}  // namespace

std::string scanModeName(ScanMode mode) {
  switch (mode) {
    case ScanMode::SurfaceSamples:
      return "surface";
    case ScanMode::DepthViews:
      return "depth";
    case ScanMode::RemeshedSurface:
      return "remesh";
  }
  return "unknown";
}

void validateVirtualScanOptions(const VirtualScanOptions& options) {
  const VirtualScanOptions& o = options;
  if (o.mode == ScanMode::SurfaceSamples) require(o.num_points >= 1, "num_points", o.num_points, ">= 1");
  if (o.mode == ScanMode::DepthViews) {
    require(o.num_views >= 1, "num_views", o.num_views, ">= 1 (cameras around the body)");
    require(std::isfinite(o.first_view_azimuth_degrees), "first_view_azimuth_degrees", o.first_view_azimuth_degrees,
            "finite");
    require(o.camera_distance > 0.0 && std::isfinite(o.camera_distance), "camera_distance", o.camera_distance,
            "> 0 metres");
    require(std::isfinite(o.camera_height_fraction), "camera_height_fraction", o.camera_height_fraction, "finite");
    require(o.image_width >= 1 && o.image_width <= 16384, "image_width", o.image_width, "in [1, 16384] pixels");
    require(o.image_height >= 1 && o.image_height <= 16384, "image_height", o.image_height, "in [1, 16384] pixels");
    require(o.vertical_field_of_view_degrees > 0.0 && o.vertical_field_of_view_degrees < 170.0,
            "vertical_field_of_view_degrees", o.vertical_field_of_view_degrees, "in (0, 170)");
    require(o.max_incidence_degrees > 0.0 && o.max_incidence_degrees <= 90.0, "max_incidence_degrees",
            o.max_incidence_degrees, "in (0, 90]");
  } else if (o.partial) {
    throw Error("VirtualScanOptions: partial (a single view) needs mode DepthViews, got mode " + scanModeName(o.mode));
  }
  if (o.mode == ScanMode::RemeshedSurface) {
    require(o.remesh_vertices >= 4, "remesh_vertices", o.remesh_vertices, ">= 4");
    require(o.remesh_vertices <= 10000000, "remesh_vertices", o.remesh_vertices, "<= 10000000");
    require(o.outlier_fraction == 0.0, "outlier_fraction", o.outlier_fraction,
            "0 for a remeshed surface (outliers are points, a mesh has none)");
  }
  require(o.noise_mm >= 0.0 && std::isfinite(o.noise_mm), "noise_mm", o.noise_mm,
          ">= 0 (a standard deviation in millimetres)");
  require(o.outlier_fraction >= 0.0 && o.outlier_fraction < 1.0, "outlier_fraction", o.outlier_fraction,
          "in [0, 1) (the fraction of the cloud's points that are outliers)");
  require(o.outlier_box_margin >= 0.0 && std::isfinite(o.outlier_box_margin), "outlier_box_margin",
          o.outlier_box_margin, ">= 0");
  require(o.near_surface_outlier_share >= 0.0 && o.near_surface_outlier_share <= 1.0, "near_surface_outlier_share",
          o.near_surface_outlier_share, "in [0, 1]");
  require(o.near_surface_outlier_min_mm >= 0.0, "near_surface_outlier_min_mm", o.near_surface_outlier_min_mm, ">= 0");
  require(
      o.near_surface_outlier_max_mm >= o.near_surface_outlier_min_mm && std::isfinite(o.near_surface_outlier_max_mm),
      "near_surface_outlier_max_mm", o.near_surface_outlier_max_mm, ">= near_surface_outlier_min_mm");
  require(o.num_holes >= 0, "num_holes", o.num_holes, ">= 0");
  require(o.hole_radius > 0.0 && std::isfinite(o.hole_radius), "hole_radius", o.hole_radius, "> 0 metres");
}

TriangleMesh VirtualScan::mesh() const {
  TriangleMesh result;
  result.vertices = cloud.points;
  result.faces = faces;
  result.normals = cloud.normals;
  return result;
}

Eigen::Vector3d VirtualScan::sourcePoint(int i) const {
  if (i < 0 || i >= numPoints()) {
    throw Error("VirtualScan::sourcePoint: point " + std::to_string(i) + " out of range (the scan has " +
                std::to_string(numPoints()) + " points)");
  }
  if (source_faces[i] < 0) throw Error("VirtualScan::sourcePoint: point " + std::to_string(i) + " is an outlier");
  return virtual_scanner::barycentricPoint(surface, source_faces[i], source_barycentric.row(i).transpose());
}

std::vector<int> VirtualScan::seenSurfaceVertices(double radius) const {
  std::vector<int> surface_rows;
  for (int i = 0; i < numPoints(); ++i) {
    if (source_faces[i] >= 0) surface_rows.push_back(i);
  }
  std::vector<int> seen;
  if (surface_rows.empty()) return seen;
  Points surface_points(static_cast<Eigen::Index>(surface_rows.size()), 3);
  for (std::size_t n = 0; n < surface_rows.size(); ++n) surface_points.row(n) = cloud.points.row(surface_rows[n]);
  const KdTree tree(surface_points);
  Eigen::VectorXd squared;
  tree.nearestIndices(surface.vertices, &squared);
  for (Eigen::Index v = 0; v < squared.size(); ++v) {
    if (squared[v] < radius * radius) seen.push_back(static_cast<int>(v));
  }
  return seen;
}

VirtualScan virtualScanOfMesh(const TriangleMesh& surface, const VirtualScanOptions& options) {
  validateVirtualScanOptions(options);
  const virtual_scanner::SurfaceGeometry geometry = virtual_scanner::surfaceGeometry(surface);
  VirtualScan scan;
  scan.options = options;
  scan.surface.vertices = surface.vertices;
  scan.surface.faces = surface.faces;

  // 1. Surface points of the chosen kind.
  Random sampling_random = virtual_scanner::stageRandom(options.seed, kSamplingStage);
  SourcePoints points;
  if (options.mode == ScanMode::SurfaceSamples) {
    const int num_surface =
        options.num_points - static_cast<int>(std::lround(options.outlier_fraction * options.num_points));
    points = virtual_scanner::sampleSurface(surface, geometry, num_surface, sampling_random);
  } else if (options.mode == ScanMode::DepthViews) {
    scan.view_positions = virtual_scanner::depthViewPositions(geometry, options);
    points = virtual_scanner::castDepthViews(surface, geometry, scan.view_positions, options);
  } else {
    virtual_scanner::Remeshed remeshed = virtual_scanner::remeshSurface(surface, geometry, options, sampling_random);
    points = std::move(remeshed.vertices);
    scan.faces = std::move(remeshed.faces);
  }

  // 2. Holes: drop the points whose source point lies in a geodesic-ish ball.
  Random hole_random = virtual_scanner::stageRandom(options.seed, kHoleStage);
  const SourcePoints centres = virtual_scanner::sampleSurface(surface, geometry, options.num_holes, hole_random);
  scan.hole_centres.resize(options.num_holes, 3);
  scan.hole_normals.resize(options.num_holes, 3);
  for (int h = 0; h < options.num_holes; ++h) {
    scan.hole_centres.row(h) =
        virtual_scanner::barycentricPoint(surface, centres.faces[h], centres.barycentric[h]).transpose();
    scan.hole_normals.row(h) = geometry.face_normals.row(centres.faces[h]);
  }
  if (options.num_holes > 0) {
    std::vector<char> keep(points.faces.size(), 1);
    const double radius_squared = options.hole_radius * options.hole_radius;
    for (size_t i = 0; i < keep.size(); ++i) {
      const Eigen::RowVector3d point =
          virtual_scanner::barycentricPoint(surface, points.faces[i], points.barycentric[i]).transpose();
      for (int h = 0; h < options.num_holes && keep[i]; ++h) {
        if ((point - scan.hole_centres.row(h)).squaredNorm() < radius_squared &&
            geometry.face_normals.row(points.faces[i]).dot(scan.hole_normals.row(h)) > 0.0) {
          keep[i] = 0;
        }
      }
    }
    if (options.mode == ScanMode::RemeshedSurface) {
      keepMeshVertices(points, scan.faces, keep);
    } else {
      keepPoints(points, keep);
    }
  }

  if (points.faces.empty()) {
    throw Error("virtual scanner: the " + std::to_string(options.num_holes) + " holes of radius " +
                number(options.hole_radius) + " m removed every point; use fewer or smaller holes");
  }

  // 3. Outlier slots, spread at random among the surface points.
  const int num_surface = static_cast<int>(points.faces.size());
  const double fraction = options.outlier_fraction;
  const int num_outliers = static_cast<int>(std::lround(fraction * num_surface / (1.0 - fraction)));
  const int num_near_surface = static_cast<int>(std::lround(options.near_surface_outlier_share * num_outliers));
  const int total = num_surface + num_outliers;
  Random outlier_random = virtual_scanner::stageRandom(options.seed, kOutlierStage);
  std::vector<char> is_outlier(total, 0);
  std::fill(is_outlier.begin(), is_outlier.begin() + num_outliers, 1);
  std::shuffle(is_outlier.begin(), is_outlier.end(), outlier_random);

  // 4. Points with noise, outliers, ground truth.
  const bool depth = options.mode == ScanMode::DepthViews;
  scan.num_outliers = num_outliers;
  scan.cloud.points.resize(total, 3);
  if (options.include_normals) scan.cloud.normals.resize(total, 3);
  scan.source_faces.resize(total);
  scan.source_barycentric.setZero(total, 3);
  if (depth) {
    scan.view_indices.resize(total);
    scan.sensor_positions.resize(total, 3);
  }
  Random noise_random = virtual_scanner::stageRandom(options.seed, kNoiseStage);
  std::normal_distribution<double> noise(0.0, options.noise_mm / 1000.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::uniform_int_distribution<int> pick_surface_point(0, std::max(0, num_surface - 1));
  std::uniform_int_distribution<int> pick_view(0, std::max(0, static_cast<int>(scan.view_positions.rows()) - 1));
  const Eigen::Vector3d extent = geometry.upper - geometry.lower;
  const Eigen::Vector3d box_lower = geometry.lower - options.outlier_box_margin * extent;
  const Eigen::Vector3d box_extent = (1.0 + 2.0 * options.outlier_box_margin) * extent;
  int next_surface = 0;
  int outliers_placed = 0;
  for (int i = 0; i < total; ++i) {
    if (!is_outlier[i]) {
      const int s = next_surface++;
      const double offset = options.noise_mm > 0.0 ? noise(noise_random) : 0.0;
      scan.cloud.points.row(i) = (virtual_scanner::barycentricPoint(surface, points.faces[s], points.barycentric[s]) +
                                  offset * points.directions[s])
                                     .transpose();
      scan.source_faces[i] = points.faces[s];
      scan.source_barycentric.row(i) = points.barycentric[s].transpose();
      if (options.include_normals) scan.cloud.normals.row(i) = geometry.face_normals.row(points.faces[s]);
      if (depth) scan.view_indices[i] = points.view_indices[s];
      continue;
    }
    scan.source_faces[i] = -1;
    if (outliers_placed++ < num_near_surface) {
      // A flying pixel: a surface point pushed along its ray / normal.
      const int s = pick_surface_point(outlier_random);
      const double distance =
          (options.near_surface_outlier_min_mm +
           uniform(outlier_random) * (options.near_surface_outlier_max_mm - options.near_surface_outlier_min_mm)) /
          1000.0;
      const double sign = uniform(outlier_random) < 0.5 ? -1.0 : 1.0;
      scan.cloud.points.row(i) = (virtual_scanner::barycentricPoint(surface, points.faces[s], points.barycentric[s]) +
                                  sign * distance * points.directions[s])
                                     .transpose();
      if (depth) scan.view_indices[i] = points.view_indices[s];
    } else {
      for (int axis = 0; axis < 3; ++axis)
        scan.cloud.points(i, axis) = box_lower[axis] + uniform(outlier_random) * box_extent[axis];
      if (depth) scan.view_indices[i] = pick_view(outlier_random);
    }
    if (options.include_normals) scan.cloud.normals.row(i) = randomUnitVector(outlier_random).transpose();
  }
  if (depth) {
    for (int i = 0; i < total; ++i) scan.sensor_positions.row(i) = scan.view_positions.row(scan.view_indices[i]);
  }
  return scan;
}

VirtualScan virtualScanOfBody(const BodyModel& model, const BodyParameters& parameters,
                              const VirtualScanOptions& options) {
  validateVirtualScanOptions(options);
  VirtualScan scan = virtualScanOfMesh(posedMesh(model, parameters), options);
  scan.parameters = parameters;
  return scan;
}

}  // namespace humanfit
