// Graphs of a shape's edges (edge_graph.h).
#include "humanfit/core/internal/edge_graph.h"

#include <algorithm>

namespace humanfit::internal {

Graph graphFromEdges(const Points& vertices, std::vector<std::pair<int, int>>& edges) {
  const int n = static_cast<int>(vertices.rows());
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  Graph graph;
  graph.offsets.assign(n + 1, 0);
  for (const auto& edge : edges) ++graph.offsets[edge.first + 1];
  for (int v = 0; v < n; ++v) graph.offsets[v + 1] += graph.offsets[v];
  graph.neighbors.resize(edges.size());
  graph.lengths.resize(edges.size());
  for (std::size_t e = 0; e < edges.size(); ++e) {
    graph.neighbors[e] = edges[e].second;
    graph.lengths[e] = (vertices.row(edges[e].first) - vertices.row(edges[e].second)).norm();
  }
  return graph;
}

Graph meshGraph(const TriangleMesh& shape) {
  std::vector<std::pair<int, int>> edges;
  edges.reserve(6 * shape.numFaces());
  for (int f = 0; f < shape.numFaces(); ++f) {
    for (int c = 0; c < 3; ++c) {
      const int a = shape.faces(f, c), b = shape.faces(f, (c + 1) % 3);
      if (a == b) continue;
      edges.emplace_back(a, b);
      edges.emplace_back(b, a);
    }
  }
  return graphFromEdges(shape.vertices, edges);
}

}  // namespace humanfit::internal
