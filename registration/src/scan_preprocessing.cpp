// preprocessScan: validation, scale, duplicates, small components, normals and the working
// shape (the math is in scan_preprocessing.h; the pieces in scan_cleaning.cpp and
// working_shape.cpp).
#include "humanfit/registration/scan_preprocessing.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <tuple>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "humanfit/core/error.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/core/mesh_area.h"
#include "humanfit/core/mesh_checks.h"
#include "humanfit/core/mesh_normals.h"
#include "humanfit/fitting/normal_orientation.h"
#include "humanfit/spectral/weld_vertices.h"
#include "scan_preprocessing_internal.h"

namespace humanfit {
namespace {

std::string format(const char* pattern, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), pattern, value);
  return buffer;
}

bool allFinite(const Eigen::RowVector3d& row) { return row.allFinite(); }

void validateScan(const TriangleMesh& scan) {
  if (scan.numVertices() == 0) throw Error("preprocessScan: the scan has no points");
  requireFiniteRows(scan.vertices, "preprocessScan: ", "scan point");
  if (scan.hasNormals()) {
    if (scan.normals.rows() != scan.numVertices()) {
      throw Error("preprocessScan: the scan has " + std::to_string(scan.normals.rows()) + " normals for " +
                  std::to_string(scan.numVertices()) + " points");
    }
    for (int i = 0; i < scan.numVertices(); ++i) {
      if (!allFinite(scan.normals.row(i)) || scan.normals.row(i).squaredNorm() == 0) {
        throw Error("preprocessScan: the normal of scan point " + std::to_string(i) + " is zero or not finite");
      }
    }
  }
  requireFaceIndicesInRange(scan.faces, scan.numVertices(), "preprocessScan: scan ");
}

struct ScaleChoice {
  double scale = 1.0;
  ScaleMode mode = ScaleMode::None;
  std::string reason;
};

void requireReference(const TriangleMesh& reference, bool faces, const char* mode) {
  if (reference.numVertices() == 0 || (faces && reference.numFaces() == 0)) {
    throw Error(std::string("preprocessScan: ") + mode + " scaling needs a reference mesh with vertices" +
                (faces ? " and faces" : "") + "; the reference given is empty");
  }
}

ScaleChoice areaScale(const TriangleMesh& scan, const TriangleMesh& reference) {
  if (scan.numFaces() == 0) {
    throw Error("preprocessScan: area scaling needs a mesh, but the scan is a point cloud (use scale mode height)");
  }
  requireReference(reference, true, "area");
  const double scan_area = surfaceArea(scan);
  if (!(scan_area > 0))
    throw Error("preprocessScan: the scan's faces have zero total area; it cannot be scaled by area");
  const double reference_area = surfaceArea(reference);
  ScaleChoice choice;
  choice.scale = std::sqrt(reference_area / scan_area);
  choice.mode = ScaleMode::Area;
  choice.reason =
      "area " + format("%.4g", scan_area) + " matched to the reference's " + format("%.4g m^2", reference_area);
  return choice;
}

ScaleChoice heightScale(const TriangleMesh& scan, const TriangleMesh& reference) {
  requireReference(reference, false, "height");
  const double scan_height = principalHeight(scan.vertices);
  if (!(scan_height > 0)) throw Error("preprocessScan: the scan's points all coincide; it cannot be scaled by height");
  const double reference_height = principalHeight(reference.vertices);
  ScaleChoice choice;
  choice.scale = reference_height / scan_height;
  choice.mode = ScaleMode::Height;
  choice.reason =
      "height " + format("%.4g", scan_height) + " matched to the reference's " + format("%.4g m", reference_height);
  return choice;
}

// The scale for `scan` (vertices and faces in input units) by options.scale_mode.
ScaleChoice chooseScale(const TriangleMesh& scan, const TriangleMesh& reference, const PreprocessOptions& options) {
  switch (options.scale_mode) {
    case ScaleMode::None:
      return {1.0, ScaleMode::None, "kept"};
    case ScaleMode::Area:
      return areaScale(scan, reference);
    case ScaleMode::Height:
      return heightScale(scan, reference);
    case ScaleMode::Auto:
      break;
  }
  struct Unit {
    double factor;
    const char* name;
  };
  static const std::array<Unit, 4> units{
      {{1.0, "metres"}, {0.01, "centimetres"}, {0.001, "millimetres"}, {0.0254, "inches"}}};
  const double height = principalHeight(scan.vertices);
  // A standing-size extent first, then a compact one (a crouching body, a crop).
  for (const auto& [low, high, kind] :
       {std::make_tuple(options.min_plausible_height, options.max_plausible_height, ""),
        std::make_tuple(options.min_compact_height, options.min_plausible_height, ", compact: crouching or cropped")}) {
    for (const Unit& unit : units) {
      const double metres = unit.factor * height;
      if (metres >= low && metres <= high) {
        return {unit.factor, ScaleMode::Auto,
                std::string("unit ") + unit.name + " (height " + format("%.4g", height) + " -> " +
                    format("%.3f m", metres) + kind + ")"};
      }
    }
  }
  ScaleChoice fallback = scan.numFaces() > 0 ? areaScale(scan, reference) : heightScale(scan, reference);
  fallback.reason = "no unit gives a height in [" + format("%.2f", options.min_compact_height) + ", " +
                    format("%.2f", options.max_plausible_height) + "] m; " + fallback.reason;
  return fallback;
}

// Keeps the vertices with keep[v], in order; re-indexes faces (faces with a removed corner
// are dropped; there are none when whole components are removed). index_in_input follows.
void keepVertices(TriangleMesh& mesh, std::vector<int>& index_in_input, const std::vector<bool>& keep) {
  std::vector<int> new_index(mesh.numVertices(), -1);
  int count = 0;
  for (int v = 0; v < mesh.numVertices(); ++v) {
    if (keep[v]) new_index[v] = count++;
  }
  TriangleMesh kept;
  kept.vertices.resize(count, 3);
  if (mesh.hasNormals()) kept.normals.resize(count, 3);
  if (mesh.hasColors()) kept.colors.resize(count, 3);
  std::vector<int> kept_index(count);
  for (int v = 0; v < mesh.numVertices(); ++v) {
    if (new_index[v] < 0) continue;
    kept.vertices.row(new_index[v]) = mesh.vertices.row(v);
    if (mesh.hasNormals()) kept.normals.row(new_index[v]) = mesh.normals.row(v);
    if (mesh.hasColors()) kept.colors.row(new_index[v]) = mesh.colors.row(v);
    kept_index[new_index[v]] = index_in_input[v];
  }
  std::vector<Eigen::Vector3i> faces;
  faces.reserve(mesh.numFaces());
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const Eigen::Vector3i face(new_index[mesh.faces(f, 0)], new_index[mesh.faces(f, 1)], new_index[mesh.faces(f, 2)]);
    if (face.minCoeff() >= 0) faces.push_back(face);
  }
  kept.faces.resize(static_cast<int>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) kept.faces.row(static_cast<int>(f)) = faces[f].transpose();
  mesh = std::move(kept);
  index_in_input = std::move(kept_index);
}

// Removes components with fewer than min_fraction of the points (the largest always stays).
void removeSmallComponents(TriangleMesh& mesh, std::vector<int>& index_in_input, bool is_mesh,
                           const PreprocessOptions& options, PreprocessSummary& summary) {
  const preprocessing::Components components =
      is_mesh ? preprocessing::meshComponents(mesh.faces, mesh.numVertices())
              : preprocessing::cloudComponents(mesh.vertices, options.component_spacing_factor,
                                               options.component_neighbors);
  const int largest =
      static_cast<int>(std::max_element(components.sizes.begin(), components.sizes.end()) - components.sizes.begin());
  const double minimum = options.min_component_fraction * mesh.numVertices();
  std::vector<bool> keep_component(components.sizes.size());
  for (std::size_t c = 0; c < components.sizes.size(); ++c) {
    keep_component[c] = static_cast<int>(c) == largest || components.sizes[c] >= minimum;
    if (!keep_component[c]) {
      ++summary.removed_components;
      summary.removed_component_points += components.sizes[c];
    }
  }
  std::vector<bool> keep(mesh.numVertices());
  for (int v = 0; v < mesh.numVertices(); ++v) {
    const int label = components.label[v];
    if (label < 0) ++summary.unreferenced_vertices;
    keep[v] = label >= 0 && keep_component[label];
  }
  keepVertices(mesh, index_in_input, keep);
}

// Vertices whose normal has no direction (faces of zero area around them, or a zero normal
// given) take the normal of the nearest vertex that has one, so every later stage gets unit
// normals; they are counted in the summary.
void borrowMissingNormals(TriangleMesh& mesh, PreprocessSummary& summary) {
  std::vector<int> valid, missing;
  for (int v = 0; v < mesh.numVertices(); ++v) {
    const double length = mesh.normals.row(v).norm();
    if (std::isfinite(length) && length > 1e-12) {
      mesh.normals.row(v) /= length;
      valid.push_back(v);
    } else {
      missing.push_back(v);
    }
  }
  summary.borrowed_normals = static_cast<int>(missing.size());
  if (missing.empty()) return;
  if (valid.empty()) throw Error("preprocessScan: no vertex of the scan has a normal (every face has zero area)");
  Points valid_points(static_cast<Eigen::Index>(valid.size()), 3);
  for (std::size_t k = 0; k < valid.size(); ++k)
    valid_points.row(static_cast<Eigen::Index>(k)) = mesh.vertices.row(valid[k]);
  const KdTree tree(valid_points);
  for (int v : missing) mesh.normals.row(v) = mesh.normals.row(valid[tree.nearest(mesh.vertices.row(v).transpose())]);
}

void computeNormals(TriangleMesh& mesh, bool is_mesh, const PreprocessOptions& options,
                    const ProgressCallback& progress, PreprocessSummary& summary) {
  if (mesh.hasNormals()) {
    summary.normals_source = "input";  // normalised by borrowMissingNormals
    return;
  }
  if (is_mesh) {
    // The faces wound consistently first (a scan's mesh may hold patches wound the other
    // way, whose vertex normals would point inward or cancel), then outward by the sign of
    // the enclosed volume.
    const Triangles wound = consistentlyWoundFaces(mesh.faces);
    const Eigen::Index rewound = (wound.array() != mesh.faces.array()).rowwise().any().count();
    mesh.normals = vertexNormals(mesh.vertices, wound);
    const bool flipped = preprocessing::signedVolume(mesh.vertices, wound) < 0;
    if (flipped) mesh.normals = -mesh.normals;
    std::string details = rewound > 0 ? std::to_string(rewound) + " rewound" : "";
    if (flipped) details += details.empty() ? "flipped" : ", flipped";
    summary.normals_source = details.empty() ? "faces" : "faces (" + details + ")";
    return;
  }
  ProgressCallback forward;
  if (progress)
    forward = [&progress](const std::string&, double fraction) { progress("preprocessing: normals", fraction); };
  mesh.normals = estimateNormals(mesh.vertices, options.normals, forward).normals;
  NormalOrientationOptions orientation;
  orientation.method = OrientationMethod::MinimumSpanningTree;
  orientation.k = options.orientation_neighbors;
  orientNormals(mesh.vertices, mesh.normals, orientation);
  summary.normals_source = "estimated";
  // The spanning tree makes the signs consistent, but on an open scan its seeds cannot tell
  // outward from inward, so they may all be inward. The divergence
  // theorem decides: for outward normals of a closed surface, the integral of n . (p - c)
  // is 3 times the enclosed volume, so positive (the points sample the surface about
  // evenly; for an open or partial scan the visible side still bulges outward).
  const Eigen::RowVector3d centroid = mesh.vertices.colwise().mean();
  const double flux = ((mesh.vertices.rowwise() - centroid).array() * mesh.normals.array()).sum();
  if (flux < 0) {
    mesh.normals = -mesh.normals;
    summary.normals_source = "estimated (flipped by the flux test)";
  }
}

void buildWorkingShape(PreparedScan& prepared, bool is_mesh, const PreprocessOptions& options) {
  const TriangleMesh& mesh = prepared.mesh;
  // Large scans are thinned first: meshes clustered, clouds spaced evenly.
  const bool thin = options.cluster_above_vertices > 0 && mesh.numVertices() > options.cluster_above_vertices;
  const int thinned = std::max(options.clustered_vertices, options.working_vertices);
  if (mesh.numVertices() <= options.working_vertices) {
    prepared.working = mesh;
    prepared.working_to_mesh = Eigen::VectorXi::LinSpaced(mesh.numVertices(), 0, mesh.numVertices() - 1);
  } else if (is_mesh) {
    preprocessing::DecimatedMesh clustered;
    if (thin) clustered = preprocessing::clusterMesh(mesh, thinned);
    preprocessing::DecimatedMesh decimated = preprocessing::decimateMesh(
        thin ? clustered.mesh : mesh, options.working_vertices, options.max_normal_deviation_degrees);
    if (thin) {
      for (int& v : decimated.original) v = clustered.original[v];
      prepared.summary.working_clustered_vertices = clustered.mesh.numVertices();
    }
    prepared.working.vertices = std::move(decimated.mesh.vertices);
    prepared.working.faces = std::move(decimated.mesh.faces);
    prepared.working_to_mesh = std::move(decimated.original);
    prepared.summary.working_refused_faces = decimated.refused_faces;
  } else {
    prepared.working_to_mesh =
        thin ? preprocessing::thinnedFarthestPointSample(mesh.vertices, options.working_vertices, thinned,
                                                         &prepared.summary.working_clustered_vertices)
             : preprocessing::farthestPointSample(mesh.vertices, options.working_vertices);
    prepared.working.vertices.resize(prepared.working_to_mesh.size(), 3);
    for (int i = 0; i < prepared.working_to_mesh.size(); ++i) {
      prepared.working.vertices.row(i) = mesh.vertices.row(prepared.working_to_mesh[i]);
    }
  }
  if (prepared.working.normals.rows() == 0) {
    prepared.working.normals.resize(prepared.working_to_mesh.size(), 3);
    for (int i = 0; i < prepared.working_to_mesh.size(); ++i) {
      prepared.working.normals.row(i) = mesh.normals.row(prepared.working_to_mesh[i]);
    }
  }
  prepared.summary.working_vertices = prepared.working.numVertices();
  prepared.summary.working_faces = prepared.working.numFaces();
}

}  // namespace

ScaleMode parseScaleMode(const std::string& name) {
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  if (lower == "auto") return ScaleMode::Auto;
  if (lower == "area") return ScaleMode::Area;
  if (lower == "height") return ScaleMode::Height;
  if (lower == "none") return ScaleMode::None;
  throw Error("unknown scale mode '" + name + "'; expected auto, area, height or none");
}

std::string scaleModeName(ScaleMode mode) {
  switch (mode) {
    case ScaleMode::Auto:
      return "auto";
    case ScaleMode::Area:
      return "area";
    case ScaleMode::Height:
      return "height";
    case ScaleMode::None:
      return "none";
  }
  return "unknown";
}

void validatePreprocessOptions(const PreprocessOptions& options) {
  auto fail = [](const std::string& name, double value, const std::string& range) {
    throw Error("preprocessScan: option " + name + " = " + format("%g", value) + " is invalid; it must be " + range);
  };
  if (!(options.min_plausible_height > 0) || !std::isfinite(options.min_plausible_height)) {
    fail("min_plausible_height", options.min_plausible_height, "finite and > 0");
  }
  if (!(options.min_compact_height > 0) || !(options.min_compact_height <= options.min_plausible_height)) {
    fail("min_compact_height", options.min_compact_height, "> 0 and <= min_plausible_height");
  }
  if (!(options.max_plausible_height > options.min_plausible_height) || !std::isfinite(options.max_plausible_height)) {
    fail("max_plausible_height", options.max_plausible_height, "finite and > min_plausible_height");
  }
  if (!(options.duplicate_distance >= 0) || !std::isfinite(options.duplicate_distance)) {
    fail("duplicate_distance", options.duplicate_distance, "finite and >= 0");
  }
  if (!(options.min_component_fraction >= 0 && options.min_component_fraction <= 1)) {
    fail("min_component_fraction", options.min_component_fraction, "in [0, 1]");
  }
  if (!(options.component_spacing_factor > 0) || !std::isfinite(options.component_spacing_factor)) {
    fail("component_spacing_factor", options.component_spacing_factor, "finite and > 0");
  }
  if (options.component_neighbors < 1) fail("component_neighbors", options.component_neighbors, ">= 1");
  if (options.orientation_neighbors < 1) fail("orientation_neighbors", options.orientation_neighbors, ">= 1");
  if (options.working_vertices < 10) fail("working_vertices", options.working_vertices, ">= 10");
  if (options.cluster_above_vertices < 0) fail("cluster_above_vertices", options.cluster_above_vertices, ">= 0");
  if (options.clustered_vertices < 10) fail("clustered_vertices", options.clustered_vertices, ">= 10");
  if (!(options.max_normal_deviation_degrees > 0 && options.max_normal_deviation_degrees < 180)) {
    fail("max_normal_deviation_degrees", options.max_normal_deviation_degrees, "in (0, 180)");
  }
}

double principalHeight(const Points& points) {
  if (points.rows() == 0) throw Error("principalHeight: no points");
  const Eigen::RowVector3d centroid = points.colwise().mean();
  const Points centred = points.rowwise() - centroid;
  const Eigen::Matrix3d covariance = centred.transpose() * centred;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  const Eigen::Vector3d axis = solver.eigenvectors().col(2);  // eigenvalues ascend
  const Eigen::VectorXd projection = centred * axis;
  return projection.maxCoeff() - projection.minCoeff();
}

std::string PreprocessSummary::oneLine() const {
  std::string line = "preprocess: " + std::to_string(input_points) + (is_mesh ? " vertices" : " points");
  if (is_mesh) line += " / " + std::to_string(input_faces) + " faces";
  line += " -> " + std::to_string(output_points);
  if (is_mesh) line += " / " + std::to_string(output_faces);
  line += " (" + std::to_string(merged_duplicates) + " duplicates merged, " + std::to_string(removed_components) +
          " small components of " + std::to_string(removed_component_points) + " points removed";
  if (is_mesh)
    line += ", " + std::to_string(unreferenced_vertices) + " unreferenced vertices, " + std::to_string(dropped_faces) +
            " collapsed faces";
  line += "), scale " + format("%.6g", scale) + " (" + scaleModeName(scale_mode) + ": " + scale_reason + "), height " +
          format("%.3f m", height) + ", normals " + normals_source +
          (borrowed_normals > 0 ? " (" + std::to_string(borrowed_normals) + " borrowed from a neighbour)" : "") +
          ", working " + std::to_string(working_vertices) + " vertices";
  if (is_mesh) line += " / " + std::to_string(working_faces) + " faces";
  if (working_clustered_vertices > 0) {
    line += is_mesh ? " (decimated from " + std::to_string(working_clustered_vertices) + " clustered vertices)"
                    : " (sampled from " + std::to_string(working_clustered_vertices) + " evenly spaced points)";
  }
  if (working_refused_faces > 0) line += " (" + std::to_string(working_refused_faces) + " non-manifold faces left out)";
  line += ", " + format("%.2f s", seconds);
  return line;
}

PreparedScan preprocessScan(const TriangleMesh& scan, const TriangleMesh& reference, const PreprocessOptions& options,
                            const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  validatePreprocessOptions(options);
  validateScan(scan);
  const bool is_mesh = scan.numFaces() > 0;
  PreparedScan prepared;
  PreprocessSummary& summary = prepared.summary;
  summary.input_points = scan.numVertices();
  summary.input_faces = scan.numFaces();
  summary.is_mesh = is_mesh;
  if (progress) progress("preprocessing: cleaning", 0.0);

  // Duplicates, at the tolerance converted to input units by the scale of the raw scan.
  const ScaleChoice raw_scale = chooseScale(scan, reference, options);
  TriangleMesh input;
  input.vertices = scan.vertices;
  input.faces = scan.faces;
  input.normals = scan.normals;
  if (scan.hasColors() && scan.colors.rows() == scan.numVertices()) input.colors = scan.colors;
  WeldResult welded = weldDuplicateVertices(input, options.duplicate_distance / raw_scale.scale);
  summary.merged_duplicates = welded.merged_vertices;
  summary.dropped_faces = welded.dropped_faces;
  std::vector<int> index_in_input(welded.mesh.numVertices(), -1);
  for (int v = scan.numVertices() - 1; v >= 0; --v) index_in_input[welded.welded_index[v]] = v;  // first occurrence
  TriangleMesh& mesh = prepared.mesh;
  mesh = std::move(welded.mesh);
  if (is_mesh && mesh.numFaces() == 0) {
    throw Error("preprocessScan: every face of the scan collapsed when points closer than " +
                format("%g m", options.duplicate_distance) + " were merged; lower duplicate_distance");
  }

  removeSmallComponents(mesh, index_in_input, is_mesh, options, summary);
  if (progress) progress("preprocessing: cleaning", 0.5);

  // The scale again, on the cleaned scan, and applied.
  const ScaleChoice scale = chooseScale(mesh, reference, options);
  prepared.scale = scale.scale;
  summary.scale = scale.scale;
  summary.scale_mode = scale.mode;
  summary.scale_reason = scale.reason;
  mesh.vertices *= scale.scale;
  summary.height = principalHeight(mesh.vertices);
  prepared.source_index =
      Eigen::Map<const Eigen::VectorXi>(index_in_input.data(), static_cast<int>(index_in_input.size()));
  summary.output_points = mesh.numVertices();
  summary.output_faces = mesh.numFaces();
  if (progress) progress("preprocessing: cleaning", 1.0);

  computeNormals(mesh, is_mesh, options, progress, summary);
  borrowMissingNormals(mesh, summary);
  if (progress) progress("preprocessing: working shape", 0.0);
  buildWorkingShape(prepared, is_mesh, options);
  if (progress) progress("preprocessing: working shape", 1.0);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return prepared;
}

}  // namespace humanfit
