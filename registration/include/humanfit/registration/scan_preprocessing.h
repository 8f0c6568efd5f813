#pragma once
// Step 1 of the registration pipeline (docs/ARCHITECTURE.md, "One registration, step by
// step"): a raw scan (mesh or point cloud, any unit) turned into what the later stages need.
//
//   1. Validation: at least one point, finite coordinates (and normals), faces in range.
//   2. Scale (ScaleMode). The body's height is taken as its largest principal extent
//      (the range of the points along the first principal axis of their covariance), so
//      it does not depend on the scan's orientation. Auto tries the unit factors
//      1 (metres), 0.01 (centimetres), 0.001 (millimetres) and 0.0254 (inches): their
//      plausible-height intervals [1.0, 2.3] m are disjoint, so at most one fits. If none
//      does, the same units in that order are tried for a compact extent in [0.3, 1.0) m
//      (a deep squat is 0.9 m tall, a scan cropped at the waist 0.8 m); there the first
//      fit wins, so a compact body measured in inches (raw 12 to 39) is read as
//      centimetres when its raw extent is 30 or more. If none fits, Auto falls back to
//      Area for meshes and Height for point clouds:
//        Area    s = sqrt(A_reference / A_scan), A the total triangle area
//        Height  s = H_reference / H_scan
//      The scale is chosen on the raw scan (the duplicate tolerance needs it), then chosen
//      again on the cleaned scan (far-away debris no longer inflates the extent); the second
//      choice is the one applied and reported.
//   3. Duplicates: points closer than duplicate_distance (metres, after scaling) are merged
//      (first occurrence kept); mesh faces are re-indexed, faces that collapse are dropped.
//   4. Small components: meshes split into face-connected components (vertices used by
//      no face are dropped as well); point clouds into the components of the graph that
//      joins each point to its neighbours within component_spacing_factor times the median
//      nearest-neighbour spacing. Components with fewer than min_component_fraction of the
//      points are removed (the largest component always stays). The spacing is global, as
//      for a fused or depth scan of near-uniform density: on a four-view depth scan of 60k
//      points it removes 1 point, and with 2% outliers 1115 of 1216 of them (the others are
//      near-surface "flying pixels", left to the robust losses). A cloud whose density varies
//      by more than component_spacing_factor (a mesh's vertices without its faces: dense
//      hands and face) falls apart; give such a scan its faces, or raise the factor.
//   5. Normals: kept from the scan when it has them (normalised); meshes without normals
//      have their faces wound consistently first (consistentlyWoundFaces, across edges
//      shared by two faces; the summary counts the faces turned), then get area-weighted
//      vertex normals of those faces (sum of the faces' cross products), all flipped when
//      the mesh's signed volume (1/6 sum over faces of v0 . (v1 x v2)) is negative, i.e.
//      the faces wind inward; point clouds without normals get
//      estimateNormals (fitting/normal_estimation.h) oriented by a minimum spanning tree
//      (fitting/normal_orientation.h, Hoppe et al. 1992), then all flipped if their flux
//      sum_i n_i . (p_i - c) is negative (c the centroid; by the divergence theorem the
//      outward flux of a closed surface is 3 times its volume): the tree's seed is a tip
//      (a fingertip, say) whose normal is unreliable, and on its own it turned every normal
//      inward on 4 of 32 virtual scans of the default body (20k and 50k points, rest and
//      random poses). About 2.5% of the points still disagree with the true normals, most
//      of them inside the template's mouth cavity (an inner pocket).
//   6. Working shape for the spectral stage: meshes decimated to working_vertices by
//      OpenMesh quadric edge collapses (Garland and Heckbert 1997) that turn no face normal
//      by more than 60 degrees; a mesh of more than cluster_above_vertices vertices is
//      first clustered to about clustered_vertices (seeds spaced evenly, regions grown along its edges,
//      one triangle per three regions meeting at a face: Valette and Chassery 2004), as
//      each collapse costs about 50 microseconds in OpenMesh; point clouds subsampled by
//      farthest-point sampling (Euclidean; Eldar et al. 1997), which spreads the samples
//      evenly, from about clustered_vertices points kept by one pass (each at least a
//      spacing from those kept before it) when the cloud has more than
//      cluster_above_vertices. All keep a subset of the cleaned vertices, so working_to_mesh is exact, and
//      are deterministic. A scan with at most working_vertices vertices is used as it is.
// Cost (bench_preprocess, one run each, wall seconds, a 2-core VM): remeshed scans of 54k
// and 214k vertices 0.41 and 1.27 s; clouds of 100k and 200k points 1.8 and 4.8 s (normals
// and their orientation, then farthest-point sampling).
// Non-manifold faces that OpenMesh refuses are left out of the working mesh (counted).

#include <Eigen/Core>
#include <string>

#include "humanfit/core/mesh.h"
#include "humanfit/core/progress.h"
#include "humanfit/fitting/normal_estimation.h"

namespace humanfit {

enum class ScaleMode {
  Auto,    // a unit factor (m, cm, mm, inch) if one gives a plausible height, else Area / Height
  Area,    // match the reference's surface area (meshes only)
  Height,  // match the reference's largest principal extent
  None,    // keep the scan's coordinates
};

// "auto", "area", "height", "none" (case-insensitive). Throws humanfit::Error listing them.
ScaleMode parseScaleMode(const std::string& name);
std::string scaleModeName(ScaleMode mode);

struct PreprocessOptions {
  ScaleMode scale_mode = ScaleMode::Auto;
  // Plausible human heights (metres) for the Auto unit detection.
  double min_plausible_height = 1.0;
  double max_plausible_height = 2.3;
  double min_compact_height = 0.3;  // then compact extents in [min_compact_height, min_plausible_height)
  // Points closer than this (metres, after scaling) are merged; 0 merges exact duplicates only.
  double duplicate_distance = 1e-4;
  // Components with fewer than this fraction of the (deduplicated) points are removed; 0 keeps all.
  double min_component_fraction = 0.02;
  // Point clouds: two points are connected when closer than this factor times the median
  // nearest-neighbour spacing (among their component_neighbors nearest).
  double component_spacing_factor = 4.0;
  int component_neighbors = 8;
  // Normal estimation for scans without normals (point clouds; a mesh without normals gets
  // face normals instead) and the minimum-spanning-tree orientation that follows.
  NormalEstimationOptions normals;
  int orientation_neighbors = 12;
  // Vertices of the working shape (>= 10): decimated mesh / farthest-point subsample.
  int working_vertices = 6000;
  // Decimation: no collapse turns a face normal by more than this (degrees, in (0, 180)).
  double max_normal_deviation_degrees = 60.0;
  // Scans of more than cluster_above_vertices points are thinned to about
  // clustered_vertices (>= 10; working_vertices if that is more) before the working shape
  // is made from them (step 6): meshes clustered, clouds spaced evenly; 0: never. Smaller meshes are decimated from
  // their own: the clustering spaces its vertices evenly, and on a mesh with fine and coarse parts (the model's, 13k
  // vertices) it leaves the working shape 3.3 mm from 1% of the scan against the decimation's 1.1 mm.
  int cluster_above_vertices = 50000;
  int clustered_vertices = 12000;
};

struct PreprocessSummary {
  int input_points = 0;
  int input_faces = 0;
  bool is_mesh = false;
  int merged_duplicates = 0;         // points merged into an earlier one
  int dropped_faces = 0;             // faces collapsed by merging (or unused by OpenMesh), removed
  int unreferenced_vertices = 0;     // mesh vertices used by no face, removed
  int removed_components = 0;        // small components removed ...
  int removed_component_points = 0;  // ... and their points
  int output_points = 0;
  int output_faces = 0;
  double scale = 1.0;
  ScaleMode scale_mode = ScaleMode::None;  // how the scale was chosen (Auto resolves to the mode used)
  std::string scale_reason;                // e.g. "unit millimetres (height 1742.1 -> 1.742 m)"
  double height = 0.0;                     // largest principal extent after scaling, metres
  std::string normals_source;              // "input", "faces", "faces (flipped)", "faces (N rewound)",
                                           // "faces (N rewound, flipped)", "estimated" or
                                           // "estimated (flipped by the flux test)"
  int borrowed_normals = 0;                // vertices without a normal of their own (faces of no area, zero input
                                           // normals) that took the nearest vertex's
  int working_vertices = 0;
  int working_faces = 0;
  int working_clustered_vertices = 0;  // vertices of the clustered mesh decimated, or points of the
                                       // evenly spaced cloud sampled (0: neither)
  int working_refused_faces = 0;       // faces OpenMesh refused (non-manifold), not in the working mesh
  double seconds = 0.0;
  // "preprocess: 50000 points -> 49810 (12 duplicates, 1 component of 178 points), scale 0.001 (...), ..."
  std::string oneLine() const;
};

struct PreparedScan {
  TriangleMesh mesh;                // cleaned, scaled scan: vertices, faces (empty for point clouds), unit outward
                                    // normals, and the scan's colours when it has one per point
  Eigen::VectorXi source_index;     // #mesh.vertices: index of each cleaned vertex in the input scan
  double scale = 1.0;               // mesh.vertices = scale * input vertices (rows source_index)
  TriangleMesh working;             // spectral-stage shape (decimated mesh, or subsample without faces), with normals
  Eigen::VectorXi working_to_mesh;  // #working.vertices: the cleaned vertex each working vertex is (equal positions)
  PreprocessSummary summary;
};

// Throws humanfit::Error naming the first invalid option and its value.
void validatePreprocessOptions(const PreprocessOptions& options);

// Largest principal extent of the points (metres if they are): the range of their
// projections on the first principal axis. Throws humanfit::Error on an empty set.
double principalHeight(const Points& points);

// Cleans, scales, orients and decimates a scan (see the file comment).
// Inputs:
//   scan       vertices #P by 3, faces #F by 3 (empty for a point cloud), optional normals #P by 3
//   reference  the model template (rest pose), used by Area / Height scaling
//   options    see PreprocessOptions
//   progress   optional; stages "preprocessing: cleaning", "preprocessing: normals",
//              "preprocessing: working shape"
// Throws humanfit::Error on an empty scan, a non-finite point or normal (index named), a
// face index out of range (face named), invalid options, an empty reference when it is
// needed, Area scaling of a point cloud, or a scan with nothing left after cleaning.
PreparedScan preprocessScan(const TriangleMesh& scan, const TriangleMesh& reference,
                            const PreprocessOptions& options = {}, const ProgressCallback& progress = {});

}  // namespace humanfit
