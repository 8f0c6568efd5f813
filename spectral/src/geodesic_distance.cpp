#include "humanfit/spectral/geodesic_distance.h"

#include <algorithm>
#include <queue>
#include <string>
#include <unordered_map>
#include <utility>

#include "humanfit/core/error.h"
#include "humanfit/core/mesh_checks.h"

namespace humanfit {

EdgeGraph::EdgeGraph(const TriangleMesh& mesh) {
  requireFaceIndicesInRange(mesh.faces, mesh.numVertices(), "EdgeGraph: ");
  graph_ = internal::meshGraph(mesh);
}

Eigen::VectorXd EdgeGraph::distancesFrom(const std::vector<int>& sources, double max_distance) const {
  const int n = numVertices();
  if (sources.empty()) throw Error("dijkstraDistances: no source vertex given");
  Eigen::VectorXd distance = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  for (std::size_t s = 0; s < sources.size(); ++s) {
    if (sources[s] < 0 || sources[s] >= n) {
      throw Error("dijkstraDistances: source " + std::to_string(s) + " is vertex " + std::to_string(sources[s]) +
                  " but the mesh has " + std::to_string(n) + " vertices");
    }
    distance[sources[s]] = 0;
    queue.emplace(0.0, sources[s]);
  }
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > distance[v] || d > max_distance) continue;
    for (int e = graph_.offsets[v]; e < graph_.offsets[v + 1]; ++e) {
      const double candidate = d + graph_.lengths[e];
      if (candidate < distance[graph_.neighbors[e]]) {
        distance[graph_.neighbors[e]] = candidate;
        queue.emplace(candidate, graph_.neighbors[e]);
      }
    }
  }
  for (int v = 0; v < n; ++v) {
    if (distance[v] > max_distance) distance[v] = std::numeric_limits<double>::infinity();
  }
  return distance;
}

double EdgeGraph::distance(int a, int b) const {
  const int n = numVertices();
  if (a < 0 || a >= n || b < 0 || b >= n) {
    throw Error("EdgeGraph::distance: vertices " + std::to_string(a) + " and " + std::to_string(b) +
                " must be in [0, " + std::to_string(n) + ")");
  }
  if (a == b) return 0;
  std::unordered_map<int, double> distance;
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  distance[a] = 0;
  queue.emplace(0.0, a);
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (v == b) return d;
    if (d > distance[v]) continue;
    for (int e = graph_.offsets[v]; e < graph_.offsets[v + 1]; ++e) {
      const double candidate = d + graph_.lengths[e];
      auto found = distance.find(graph_.neighbors[e]);
      if (found == distance.end() || candidate < found->second) {
        distance[graph_.neighbors[e]] = candidate;
        queue.emplace(candidate, graph_.neighbors[e]);
      }
    }
  }
  return std::numeric_limits<double>::infinity();
}

Eigen::VectorXd dijkstraDistances(const TriangleMesh& mesh, const std::vector<int>& sources, double max_distance) {
  return EdgeGraph(mesh).distancesFrom(sources, max_distance);
}

}  // namespace humanfit
