#pragma once
// Step 2 of the registration pipeline: the five extremities of a human shape (head top,
// two hands, two feet) from its intrinsic geometry, the same way on the model template
// and on a scan, so they can serve as landmarks for the functional map.
//
// Geodesic distance is the shortest-path distance in a graph over the shape's vertices:
// the mesh's edges, or, for a shape without faces, the symmetric k-nearest-neighbour graph
// (an edge when either point is among the other's graph_neighbors nearest), with edges
// longer than max_edge_factor times the median edge dropped (so stray points do not bridge
// limbs). Only the largest connected component of the graph is searched.
//
// Extremities: farthest-point sampling on geodesic distance seeded at the centre
// (Plagemann, Ganapathi, Koller and Thrun 2010, "Real-time identification and localization
// of body parts from depth images", section III): with the source set S = {c}, c the vertex
// nearest the component's centroid, five times take the vertex farthest (geodesically)
// from S and add it to S. Why this rather than local maxima of the distance from the
// centre: a second point of a limb already sampled is always nearer to S than the tip of
// another limb, so every limb gives exactly one sample without a suppression radius to
// tune, and noise bumps (local maxima of a point cloud's distance field) never compete with
// limb tips. Seeding at the centre rather than at an arbitrary vertex keeps the seed itself
// (which lies nearer to S than any tip) from biasing the first choice.
//
// Labels from geodesic relations (pose-invariant): the head is the extremity with the
// smallest sum of geodesic distances to the other four (it sits between the arms and the
// legs); the hands are the two others nearest the head; the feet are the remaining two.
// Hands and feet come unordered: which is left and which right is resolved later (for the
// template by orderLeftRight, for a scan by the pipeline's symmetry check).
//
// Measured on the default body (randomPlausibleBody seeds 1-20, scanned as an 8000-vertex
// RemeshedSurface and as a 20k-point SurfaceSamples cloud, 1 mm noise): 38 of 40 scans have
// every extremity within 12 cm of its truth (head top; middle_03 and ball joints); the hand
// tips lie 2-7 cm from middle_03, the toe tips 6-8 cm from the balls. The two failures are
// the known limits of geodesic extremities:
//   - a pocket: the template's mouth cavity reaches deeper from the centre than the top of
//     the head when the head is tilted, so the head landmark lands inside the mouth, 16 cm
//     from the head top (still labelled head);
//   - topological glue: a hand resting on the hip joins the thigh in the neighbour graph of
//     a point cloud, the elbow becomes the extremity and the labels go wrong.
// Adding a farthest-from-the-centroid tie-break among near-maximal candidates was tried and
// made it worse (feet moved to the heels: 17 of 40 failed).
// Cost: about 0.03 s on a 6000-vertex working shape, 0.5-1 s on a 100k-point scan.

#include <array>

#include "humanfit/core/mesh.h"

namespace humanfit {

// Vertex indices of the extremities (-1 when unknown).
struct Extremities {
  int head = -1;
  std::array<int, 2> hands{-1, -1};
  std::array<int, 2> feet{-1, -1};
};

struct ExtremityOptions {
  // Shapes without faces: neighbours per point in the k-nearest-neighbour graph (>= 1).
  int graph_neighbors = 8;
  // Shapes without faces: edges longer than this times the median graph edge are dropped
  // (> 0; infinity keeps all).
  double max_edge_factor = 4.0;
};

// Checks graph_neighbors >= 1 and max_edge_factor > 0 (infinity allowed); throws
// humanfit::Error naming the field. findExtremities and the RegistrationTemplate
// constructor call it.
void validateExtremityOptions(const ExtremityOptions& options);

struct ExtremityResult {
  Extremities extremities;
  // #V geodesic distance of every vertex from the nearest extremity or the centre seed
  // (the last farthest-point-sampling field); +infinity outside the largest component.
  Eigen::VectorXd distance_to_samples;
  // 5 by 5 geodesic distances between [head, hand 0, hand 1, foot 0, foot 1].
  Eigen::Matrix<double, 5, 5> pairwise_geodesic = Eigen::Matrix<double, 5, 5>::Zero();
  int centre = -1;             // the seed vertex
  int component_vertices = 0;  // vertices of the largest component
};

// Finds and labels the five extremities (see the file comment).
// Inputs:
//   shape    vertices #V by 3 (finite), faces #F by 3 (may be empty: a point cloud)
//   options  see ExtremityOptions
// Returns vertex indices into shape.vertices (and the diagnostics of ExtremityResult).
// Throws humanfit::Error on a shape with fewer than 5 vertices (or fewer than 5 in its
// largest component), a non-finite vertex, a face out of range, or invalid options.
ExtremityResult findExtremitiesWithDetails(const TriangleMesh& shape, const ExtremityOptions& options = {});
Extremities findExtremities(const TriangleMesh& shape, const ExtremityOptions& options = {});

// Orders hands and feet as [left, right] for a shape in the model's rest frame (faces +Z,
// +Y up, the body's left is +X): the one with larger x first.
// Inputs:
//   extremities    indices into rest_vertices (all >= 0)
//   rest_vertices  #V by 3
// Throws humanfit::Error on an index out of range.
Extremities orderLeftRight(const Extremities& extremities, const Points& rest_vertices);

}  // namespace humanfit
