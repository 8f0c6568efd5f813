#pragma once
// The virtual scanner: a posed body (or any triangle mesh) turned into what real scanners
// deliver, together with the ground truth of every scan point. It is the source of truth
// for the fitting tests and benchmarks (docs/ARCHITECTURE.md, "Testing").
//
// Three kinds of scan (ScanMode):
//   SurfaceSamples   points drawn uniformly by area from the surface (a fused
//                    multi-view scan); noise along the true surface normal.
//   DepthViews       pinhole depth cameras on a horizontal ring around the body, each
//                    ray through a pixel centre cast against the surface (MeshRayCaster,
//                    nearest hit); only front-facing hits seen at an incidence angle up
//                    to max_incidence_degrees are kept; noise along the viewing ray.
//                    `partial` keeps the first view only.
//   RemeshedSurface  a triangle mesh of another connectivity and vertex count: the
//                    surface is midpoint-subdivided (its new vertices lie on the
//                    surface) until it has 1.5 times remesh_vertices vertices or more,
//                    decimated to remesh_vertices by quadric edge collapses (OpenMesh;
//                    Garland and Heckbert 1997) that turn no face normal by more than
//                    45 degrees, and each remaining vertex is then moved a random 5-25%
//                    of the way to a random point of one of the source faces it lies on
//                    (so no vertex keeps an original vertex position, and every vertex
//                    lies exactly on the surface); noise along the source face normal.
//                    The flat faces between the vertices deviate from a curved surface
//                    by the chord error: on the default body at 8000 vertices the face
//                    centroids and edge midpoints lie a median 0.1 mm, 99% within
//                    1 mm, at most about 3.5 mm (in the ears) from the body.
// Then, in every mode: holes (patches removed), and (point modes only) outliers.
//
// Ground truth: every scan point i that comes from the surface has a source face and
// barycentric coordinates (b0, b1, b2) on the scanned mesh (for a body: the posed model
// mesh, VirtualScan::surface), with
//   scan point = b0 v[f0] + b1 v[f1] + b2 v[f2] + noise_i * direction_i,
// direction_i the unit viewing ray (DepthViews) or the source face's unit normal (other
// modes), noise_i ~ N(0, (noise_mm / 1000)^2). Outliers have source face -1.
//
// Deterministic: the same surface, options and seed give the same scan, bit for bit,
// on the same platform (std::mt19937_64 and libstdc++'s distributions).

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/core/mesh.h"

namespace humanfit {

enum class ScanMode {
  SurfaceSamples,   // uniform surface samples
  DepthViews,       // ray-cast depth images
  RemeshedSurface,  // a mesh of another connectivity
};

// "surface", "depth", "remesh" (as the CLI spells them).
std::string scanModeName(ScanMode mode);

struct VirtualScanOptions {
  ScanMode mode = ScanMode::SurfaceSamples;

  // SurfaceSamples: points in the cloud before holes are cut, outliers included
  // (round(outlier_fraction * num_points) of them are outliers).
  int num_points = 50000;

  // DepthViews. The cameras sit on a horizontal ring (+Y up) around the centre of the
  // surface's bounding box, at camera_distance from its vertical axis and at
  // camera_height_fraction of the box's height above its bottom (chest height for a
  // standing body), and look at the box centre. View v sits at azimuth
  // first_view_azimuth_degrees + v 360 / num_views about +Y, azimuth 0 being in front of
  // the body (+Z: the body faces +Z). The defaults see a standing adult whole.
  int num_views = 4;
  bool partial = false;  // true: only the first view (a single partial view)
  double first_view_azimuth_degrees = 0.0;
  double camera_distance = 2.5;          // metres, > 0
  double camera_height_fraction = 0.72;  // of the bounding box's height
  int image_width = 640;                 // pixels, one ray per pixel centre
  int image_height = 480;
  double vertical_field_of_view_degrees = 55.0;  // the horizontal one follows from the aspect ratio
  // Hits seen more obliquely than this (angle between the surface normal and the direction
  // to the camera) are dropped, as real depth sensors return nothing at grazing angles.
  double max_incidence_degrees = 80.0;

  // RemeshedSurface: vertices of the new mesh (reached exactly unless the no-fold rule
  // stops the decimation earlier; then it has a few more).
  int remesh_vertices = 8000;

  // Standard deviation of the Gaussian noise, millimetres (>= 0).
  double noise_mm = 0.0;

  // Fraction of the final cloud's points that are outliers, in [0, 1): with N surface
  // points left after holes, round(outlier_fraction N / (1 - outlier_fraction)) are added
  // (SurfaceSamples draws (1 - outlier_fraction) num_points surface points). Point modes only.
  double outlier_fraction = 0.0;
  // Outliers are uniform in the surface's bounding box grown by this fraction of its size
  // on every side ...
  double outlier_box_margin = 0.25;
  // ... except this share of them (in [0, 1]), which are near-surface outliers ("flying
  // pixels"): a surface point moved along its ray (DepthViews) or normal (SurfaceSamples)
  // by a distance uniform in [min, max] millimetres, towards or away from the sensor.
  double near_surface_outlier_share = 0.0;
  double near_surface_outlier_min_mm = 20.0;
  double near_surface_outlier_max_mm = 100.0;

  // Holes: num_holes patches removed around surface points drawn uniformly by area. A patch
  // is a geodesic-ish ball: every scan point (RemeshedSurface: every vertex, with its faces)
  // whose source point lies within hole_radius (metres) of the centre and whose source face
  // normal makes an angle below 90 degrees with the centre's normal (so the far side of a
  // thin limb survives).
  int num_holes = 0;
  double hole_radius = 0.05;

  // Write the true surface normals (the source faces' unit normals; outliers get random unit
  // vectors) into the cloud. Real scanners deliver none, hence off by default.
  bool include_normals = false;

  uint64_t seed = 1;
};

// Throws humanfit::Error naming the first invalid option, its value and the valid range.
void validateVirtualScanOptions(const VirtualScanOptions& options);

// A scan with its ground truth. Sizes: #P scan points.
struct VirtualScan {
  // The scan points (with normals when include_normals); RemeshedSurface: the vertices of
  // the new mesh.
  PointCloud cloud;
  // RemeshedSurface: #F' by 3 triangles over cloud.points; empty in the point modes.
  Triangles faces;

  // Ground truth per scan point.
  Eigen::VectorXi source_faces;  // #P: face of `surface`, -1 for outliers
  Points source_barycentric;     // #P by 3: weights of the source face's corners (0 for outliers)
  Eigen::VectorXi view_indices;  // DepthViews: #P view that saw the point; empty otherwise
  Points sensor_positions;       // DepthViews: #P by 3 camera centre of that view; empty otherwise
  int num_outliers = 0;

  Points view_positions;  // DepthViews: #views by 3 camera centres
  Points hole_centres;    // #holes by 3, on the surface
  Points hole_normals;    // #holes by 3, unit normals of the surface there

  TriangleMesh surface;        // the scanned mesh the ground truth refers to
  BodyParameters parameters;   // the body's parameters (virtualScanOfBody only)
  VirtualScanOptions options;  // the options used

  int numPoints() const { return cloud.numPoints(); }
  // The scan as a mesh (RemeshedSurface; no faces otherwise), with normals when present.
  TriangleMesh mesh() const;
  // The noise-free surface point of scan point i (its source face's barycentric point);
  // throws humanfit::Error for an outlier or an index out of range.
  Eigen::Vector3d sourcePoint(int i) const;
  // The "seen" surface: indices of the vertices of `surface` within `radius` metres of a
  // scan point that is not an outlier (depth views miss the sides they do not face, the
  // holes and the soles). What partial-scan accuracy is measured on.
  std::vector<int> seenSurfaceVertices(double radius = 0.01) const;
};

// Scans a triangle mesh (vertices #V by 3, faces #F by 3, #F >= 1).
// Throws humanfit::Error on invalid options (validateVirtualScanOptions), an empty or
// invalid mesh, or a scan that sees nothing (a camera that misses the surface entirely).
VirtualScan virtualScanOfMesh(const TriangleMesh& surface, const VirtualScanOptions& options = {});

// Scans the body posed by `parameters` (posedMesh with pose blend shapes), and records the
// parameters in the result.
VirtualScan virtualScanOfBody(const BodyModel& model, const BodyParameters& parameters,
                              const VirtualScanOptions& options = {});

}  // namespace humanfit
