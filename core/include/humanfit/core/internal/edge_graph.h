#pragma once
// Internal, not part of humanfit's API (docs/library.md): a weighted graph of a shape's
// points in compressed rows, for shortest paths along a mesh's edges or a neighbour graph
// (spectral's EdgeGraph, registration's extremities and mesh clustering).
#include <utility>
#include <vector>

#include "humanfit/core/mesh.h"

namespace humanfit::internal {

// Undirected: both directions of every edge are stored; lengths are Euclidean.
struct Graph {
  std::vector<int> offsets;    // #V + 1: vertex v's edges are [offsets[v], offsets[v + 1])
  std::vector<int> neighbors;  // the other end of each edge
  std::vector<double> lengths;
  int numVertices() const { return static_cast<int>(offsets.size()) - 1; }
};

// The graph of `edges` (both directions given; sorted and deduplicated here) over vertices.
Graph graphFromEdges(const Points& vertices, std::vector<std::pair<int, int>>& edges);

// The mesh's edges.
Graph meshGraph(const TriangleMesh& shape);

}  // namespace humanfit::internal
