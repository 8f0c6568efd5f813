#pragma once
// Pieces of preprocessScan (scan_preprocessing.h) in files of their own: connected
// components (scan_cleaning.cpp) and the working shape (working_shape.cpp,
// mesh_clustering.cpp).

#include <Eigen/Core>
#include <vector>

#include "humanfit/core/mesh.h"

namespace humanfit::preprocessing {

// Component label per vertex (0..#components-1, -1 for a vertex in no component) and the
// number of vertices per component.
struct Components {
  Eigen::VectorXi label;
  std::vector<int> sizes;
};

// Face-connected components: vertices sharing a face are connected; vertices used by no
// face get label -1.
Components meshComponents(const Triangles& faces, int num_vertices);

// Components of the graph joining each point to those of its `neighbors` nearest that lie
// closer than spacing_factor times the median nearest-neighbour distance.
Components cloudComponents(const Points& points, double spacing_factor, int neighbors);

// Signed volume 1/6 sum_f v0 . (v1 x v2) (positive when the faces wind outward; computed
// about the centroid, so an open scan's missing caps matter less).
double signedVolume(const Points& vertices, const Triangles& faces);

struct DecimatedMesh {
  TriangleMesh mesh;         // vertices and faces only
  Eigen::VectorXi original;  // #mesh.vertices: index of each vertex in the input mesh
  int refused_faces = 0;     // input faces OpenMesh could not add (non-manifold)
};

// Quadric edge-collapse decimation to target_vertices (OpenMesh; no collapse turns a face
// normal by more than max_normal_deviation_degrees). Throws humanfit::Error when OpenMesh
// cannot initialise the decimater.
DecimatedMesh decimateMesh(const TriangleMesh& mesh, int target_vertices, double max_normal_deviation_degrees);

// One pass over the points in index order: a point is kept when no kept point is within
// `radius` of it (a hash grid of cell `radius` finds them). Returns the kept indices,
// ascending; on a body's surface about one per 2.6 radius^2.
std::vector<int> spacedSeeds(const Points& points, double radius);

// The radius for which spacedSeeds keeps about `count` points of a surface of `area`
// (measured on remeshed scans of the default body at 54k and 214k vertices: 11.0k and
// 11.9k kept for 12k).
double seedSpacing(double area, int count);

// Coarsens a large mesh to about target_vertices of its own vertices, fast and
// deterministically, for decimateMesh to finish: seeds spaced evenly (one pass in vertex
// order), each vertex given to the seed nearest along the edges, and a triangle for every
// three regions meeting at a face (in its winding, repeats merged). `original` holds the
// seeds. Regions meeting in a non-manifold way give faces decimateMesh refuses (counted).
DecimatedMesh clusterMesh(const TriangleMesh& mesh, int target_vertices);

// Farthest-point sampling (Euclidean) of `count` points, starting at the point farthest
// from the centroid. Each new sample only lowers the distances of points closer to it than
// the current largest distance, so a k-d tree radius search bounds the work.
// Returns `count` distinct indices (all points when count >= #P).
Eigen::VectorXi farthestPointSample(const Points& points, int count);

// farthestPointSample of the points spacedSeeds keeps, about thinned_points of them (at
// least 1.5 count, else all points; *kept_points says how many, 0 for all): a pass over a large cloud
// instead of a radius search per sample. The spacing is guessed from the points' height
// and made smaller until enough are kept (a partial scan has less area than a body).
Eigen::VectorXi thinnedFarthestPointSample(const Points& points, int count, int thinned_points, int* kept_points);

}  // namespace humanfit::preprocessing
