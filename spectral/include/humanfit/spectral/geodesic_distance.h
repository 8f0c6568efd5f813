#pragma once
// Geodesic distances along mesh edges (Dijkstra): exact shortest paths in the edge graph,
// an upper bound of the surface geodesic (typically a few percent above it on regular
// meshes). Surface geodesics by the heat method, on meshes and point clouds, are in
// heat_geodesics.h.

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "humanfit/core/internal/edge_graph.h"
#include "humanfit/core/mesh.h"

namespace humanfit {

// Shortest edge-path distance from the nearest of `sources` to every vertex.
// Inputs:
//   mesh          vertices #V by 3, faces #F by 3
//   sources       vertex indices (at least one)
//   max_distance  stop expanding beyond this distance (vertices further away get +infinity)
// Returns #V distances (+infinity for vertices not reached).
// Throws humanfit::Error on an empty or out-of-range source (named).
Eigen::VectorXd dijkstraDistances(const TriangleMesh& mesh, const std::vector<int>& sources,
                                  double max_distance = std::numeric_limits<double>::infinity());

// Edge-graph adjacency reused across many queries.
class EdgeGraph {
 public:
  explicit EdgeGraph(const TriangleMesh& mesh);
  int numVertices() const { return graph_.numVertices(); }
  // Distance from a to b (Dijkstra from a, stopped when b is settled); +infinity when b is
  // not reachable. Safe to call from several threads at once.
  double distance(int a, int b) const;
  Eigen::VectorXd distancesFrom(const std::vector<int>& sources, double max_distance) const;

 private:
  internal::Graph graph_;  // the mesh's edges
};

}  // namespace humanfit
