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
  const int n = mesh.numVertices();
  std::vector<std::pair<int, int>> edges;
  edges.reserve(6 * mesh.numFaces());
  for (int f = 0; f < mesh.numFaces(); ++f) {
    for (int c = 0; c < 3; ++c) {
      const int a = mesh.faces(f, c), b = mesh.faces(f, (c + 1) % 3);
      if (a == b) continue;
      edges.emplace_back(a, b);
      edges.emplace_back(b, a);
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  offsets_.assign(n + 1, 0);
  for (const auto& edge : edges) ++offsets_[edge.first + 1];
  for (int v = 0; v < n; ++v) offsets_[v + 1] += offsets_[v];
  neighbors_.resize(edges.size());
  lengths_.resize(edges.size());
  for (std::size_t e = 0; e < edges.size(); ++e) {
    neighbors_[e] = edges[e].second;
    lengths_[e] = (mesh.vertices.row(edges[e].first) - mesh.vertices.row(edges[e].second)).norm();
  }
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
    for (int e = offsets_[v]; e < offsets_[v + 1]; ++e) {
      const double candidate = d + lengths_[e];
      if (candidate < distance[neighbors_[e]]) {
        distance[neighbors_[e]] = candidate;
        queue.emplace(candidate, neighbors_[e]);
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
    for (int e = offsets_[v]; e < offsets_[v + 1]; ++e) {
      const double candidate = d + lengths_[e];
      auto found = distance.find(neighbors_[e]);
      if (found == distance.end() || candidate < found->second) {
        distance[neighbors_[e]] = candidate;
        queue.emplace(candidate, neighbors_[e]);
      }
    }
  }
  return std::numeric_limits<double>::infinity();
}

Eigen::VectorXd dijkstraDistances(const TriangleMesh& mesh, const std::vector<int>& sources, double max_distance) {
  return EdgeGraph(mesh).distancesFrom(sources, max_distance);
}

}  // namespace humanfit
