#pragma once
// Consistent orientation (sign) of unoriented normals.
//
//   MinimumSpanningTree  Hoppe, DeRose, Duchamp, McDonald and Stuetzle 1992, "Surface
//       reconstruction from unorganized points", section 3.3: over the symmetric
//       k-nearest-neighbour graph with edge cost 1 - |n_i . n_j|, the sign propagates along
//       a minimum spanning tree (Kruskal), so it crosses the surface where normals agree best.
//       The cost adds (|n_i . e| + |n_j . e|) / 2, e the unit edge direction, which keeps
//       the tree from jumping across thin gaps (opposite sheets have parallel normals).
//       One tree per connected component of the graph, seeded at the component's point
//       farthest from the component's centroid whose normal is within 30 degrees of
//       p - centroid and whose neighbours lie near its tangent plane (not an outlier off
//       the surface); that normal is turned away from the centroid (at the farthest point
//       of a closed smooth surface the outward normal is parallel to p - centroid).
//       Then majority consistency sweeps (on by default): a point flips while the graph
//       neighbours that disagree with its sign outweigh those that agree (edge weight
//       |n_i . n_j| (1 - (|n_i . e| + |n_j . e|) / 2)); this erodes the patches that one
//       tree edge across a gap narrower than the spacing turned inward. On the default body
//       it leaves 232 of the 13253 well-estimated template normals inward (239 without),
//       28 (50) of the 11057 vertices whose outward ray leaves the mesh.
//       On a single view (the largest component's normals face one way on the whole), the
//       other components take the sign that agrees with it (one_sided_mean).
//   Viewpoint            every normal faces one viewpoint: n . (viewpoint - p) >= 0.
//   SensorPositions      every normal faces its own sensor position (a scanner per point).
//   Keep                 every normal takes the sign of a reference normal (existing ones).

#include <Eigen/Core>
#include <string>

#include "humanfit/core/mesh.h"

namespace humanfit {

enum class OrientationMethod { MinimumSpanningTree, Viewpoint, SensorPositions, Keep };

struct NormalOrientationOptions {
  OrientationMethod method = OrientationMethod::MinimumSpanningTree;
  // MinimumSpanningTree: neighbours per point in the graph (more joins more components
  // but risks edges across thin gaps).
  int k = 12;
  // MinimumSpanningTree: the triangles of a mesh whose vertices are the points. When
  // given, the tree runs over the mesh's edges instead of the k nearest neighbours and
  // orients the mesh's vertex normals (the faces' winding made consistent first); each
  // normal then takes its vertex's side. Signs travel along the surface, never across a
  // gap between parts that touch (lips, toes), nor through normals that are wrong lines.
  Triangles faces;
  // MinimumSpanningTree: the consistency sweeps after the tree.
  bool consistency_sweeps = true;
  // MinimumSpanningTree: when the largest component's |mean unit normal| is above this (one
  // side of a body seen, as in a single depth view), every other component takes the sign
  // that agrees with that mean direction instead of its own seed's; 1 turns this off.
  double one_sided_mean = 0.25;
  // Viewpoint: the viewpoint in metres.
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
  // SensorPositions: #P by 3 sensor position per point.
  Points sensor_positions;
  // Keep: #P by 3 reference normals whose signs are kept (any length; zero rows leave the
  // normal as it is).
  Points reference_normals;
};

// Checks k >= 1 and one_sided_mean in [0, 1] for the minimum-spanning-tree method (the only
// one that uses them); throws
// humanfit::Error naming the field. orientNormals calls it.
void validateNormalOrientationOptions(const NormalOrientationOptions& options);

struct NormalOrientationSummary {
  int num_flipped = 0;      // normals whose sign changed
  int num_components = 0;   // spanning trees (MinimumSpanningTree), else 0
  bool mesh_edges = false;  // MinimumSpanningTree over NormalOrientationOptions::faces
  std::string oneLine() const;
};

// Flips normals in place so they are consistently oriented.
// Inputs:
//   points   #P by 3 positions, finite
//   normals  #P by 3 unit normals (input and output)
//   options  see NormalOrientationOptions
// Throws humanfit::Error on mismatched sizes (sensor positions or reference normals not
// #P by 3), or k < 1.
NormalOrientationSummary orientNormals(const Points& points, Points& normals,
                                       const NormalOrientationOptions& options = {});

// The faces with their winding made consistent across every edge that two faces share,
// breadth first from each face not yet reached: a neighbour is turned over (two corners
// swapped) when it runs the shared edge the same way. Edges of one face, or of three and
// more, are not crossed. Each connected patch keeps the winding of its first face.
Triangles consistentlyWoundFaces(const Triangles& faces);

}  // namespace humanfit
