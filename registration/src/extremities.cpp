// Extremities by centre-seeded geodesic farthest-point sampling, labelled by geodesic
// relations (the method is described in extremities.h).
#include "humanfit/registration/extremities.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include "humanfit/core/error.h"
#include "humanfit/core/internal/edge_graph.h"
#include "humanfit/core/mesh_checks.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/core/statistics.h"

namespace humanfit {
namespace {

using internal::Graph;
using internal::graphFromEdges;
using internal::meshGraph;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Symmetric k-nearest-neighbour graph without edges longer than max_edge_factor times the
// median edge.
Graph nearestNeighborGraph(const Points& points, const ExtremityOptions& options) {
  const KdTree tree(points);
  NeighborDistances squared;
  const NeighborIndices nearest = tree.kNearestAll(points, options.graph_neighbors + 1, &squared);
  std::vector<double> lengths;
  lengths.reserve(static_cast<std::size_t>(nearest.rows()) * (nearest.cols() - 1));
  for (int i = 0; i < nearest.rows(); ++i) {
    for (int k = 1; k < nearest.cols(); ++k) lengths.push_back(squared(i, k));
  }
  const std::size_t num_lengths = lengths.size();
  const double limit = options.max_edge_factor * std::sqrt(median(std::move(lengths)));
  std::vector<std::pair<int, int>> edges;
  edges.reserve(2 * num_lengths);
  for (int i = 0; i < nearest.rows(); ++i) {
    for (int k = 1; k < nearest.cols(); ++k) {
      const int j = nearest(i, k);
      if (j == i || std::sqrt(squared(i, k)) > limit) continue;
      edges.emplace_back(i, j);
      edges.emplace_back(j, i);
    }
  }
  return graphFromEdges(points, edges);
}

// Lowers `distance` to the shortest path lengths from `source` where they are shorter
// (Dijkstra that does not expand vertices whose distance did not improve).
void lowerDistances(const Graph& graph, int source, Eigen::VectorXd& distance) {
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  distance[source] = 0.0;
  queue.emplace(0.0, source);
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > distance[v]) continue;
    for (int e = graph.offsets[v]; e < graph.offsets[v + 1]; ++e) {
      const double candidate = d + graph.lengths[e];
      if (candidate < distance[graph.neighbors[e]]) {
        distance[graph.neighbors[e]] = candidate;
        queue.emplace(candidate, graph.neighbors[e]);
      }
    }
  }
}

Eigen::VectorXd distancesFrom(const Graph& graph, int source) {
  Eigen::VectorXd distance = Eigen::VectorXd::Constant(graph.numVertices(), kInfinity);
  lowerDistances(graph, source, distance);
  return distance;
}

// Vertices of the largest connected component (breadth-first search).
std::vector<int> largestComponent(const Graph& graph) {
  const int n = graph.numVertices();
  std::vector<int> label(n, -1);
  std::vector<int> best;
  std::vector<int> members;
  for (int seed = 0; seed < n; ++seed) {
    if (label[seed] >= 0) continue;
    members.assign(1, seed);
    label[seed] = seed;
    for (std::size_t next = 0; next < members.size(); ++next) {
      const int v = members[next];
      for (int e = graph.offsets[v]; e < graph.offsets[v + 1]; ++e) {
        if (label[graph.neighbors[e]] < 0) {
          label[graph.neighbors[e]] = seed;
          members.push_back(graph.neighbors[e]);
        }
      }
    }
    if (members.size() > best.size()) best.swap(members);
  }
  return best;
}

int argmaxFinite(const Eigen::VectorXd& distance) {
  int best = -1;
  for (int v = 0; v < distance.size(); ++v) {
    if (std::isfinite(distance[v]) && (best < 0 || distance[v] > distance[best])) best = v;
  }
  return best;
}

void validateShape(const TriangleMesh& shape, const ExtremityOptions& options) {
  if (shape.numVertices() < 5) {
    throw Error("findExtremities: the shape has " + std::to_string(shape.numVertices()) +
                " vertices; at least 5 are needed for head, hands and feet");
  }
  requireValidMesh(shape, "findExtremities: ");
  validateExtremityOptions(options);
}

}  // namespace

ExtremityResult findExtremitiesWithDetails(const TriangleMesh& shape, const ExtremityOptions& options) {
  validateShape(shape, options);
  const Graph graph = shape.numFaces() > 0 ? meshGraph(shape) : nearestNeighborGraph(shape.vertices, options);
  const std::vector<int> component = largestComponent(graph);
  ExtremityResult result;
  result.component_vertices = static_cast<int>(component.size());
  if (component.size() < 5) {
    throw Error("findExtremities: the largest connected part of the shape has " + std::to_string(component.size()) +
                " vertices; at least 5 are needed");
  }

  // Seed: the component's vertex nearest its centroid.
  Eigen::RowVector3d centroid = Eigen::RowVector3d::Zero();
  for (int v : component) centroid += shape.vertices.row(v);
  centroid /= static_cast<double>(component.size());
  int centre = component[0];
  for (int v : component) {
    if ((shape.vertices.row(v) - centroid).squaredNorm() < (shape.vertices.row(centre) - centroid).squaredNorm())
      centre = v;
  }
  result.centre = centre;

  // Farthest-point sampling from {centre} (distances are +infinity off the component).
  Eigen::VectorXd distance = distancesFrom(graph, centre);
  std::array<int, 5> samples{};
  for (int s = 0; s < 5; ++s) {
    samples[s] = argmaxFinite(distance);
    if (samples[s] < 0 || distance[samples[s]] == 0) {
      throw Error("findExtremities: the shape's largest part has fewer than 5 distinct points");
    }
    lowerDistances(graph, samples[s], distance);
  }
  result.distance_to_samples = distance;

  Eigen::Matrix<double, 5, 5> geodesic;
  for (int a = 0; a < 5; ++a) {
    const Eigen::VectorXd from = distancesFrom(graph, samples[a]);
    for (int b = 0; b < 5; ++b) geodesic(a, b) = from[samples[b]];
  }
  // Symmetrise (both directions are the same shortest path; this only removes round-off).
  geodesic = (0.5 * (geodesic + geodesic.transpose())).eval();

  // Head: smallest sum of distances to the others; hands: the two others nearest the head.
  int head = 0;
  geodesic.rowwise().sum().minCoeff(&head);
  std::vector<int> others;
  for (int s = 0; s < 5; ++s) {
    if (s != head) others.push_back(s);
  }
  std::sort(others.begin(), others.end(), [&](int a, int b) { return geodesic(head, a) < geodesic(head, b); });
  const std::array<int, 5> order{head, others[0], others[1], others[2], others[3]};
  result.extremities.head = samples[order[0]];
  result.extremities.hands = {samples[order[1]], samples[order[2]]};
  result.extremities.feet = {samples[order[3]], samples[order[4]]};
  for (int a = 0; a < 5; ++a) {
    for (int b = 0; b < 5; ++b) result.pairwise_geodesic(a, b) = geodesic(order[a], order[b]);
  }
  return result;
}

Extremities findExtremities(const TriangleMesh& shape, const ExtremityOptions& options) {
  return findExtremitiesWithDetails(shape, options).extremities;
}

Extremities orderLeftRight(const Extremities& extremities, const Points& rest_vertices) {
  auto check = [&](int index, const char* what) {
    if (index < 0 || index >= rest_vertices.rows()) {
      throw Error(std::string("orderLeftRight: the ") + what + " is vertex " + std::to_string(index) +
                  ", outside [0, " + std::to_string(rest_vertices.rows()) + ")");
    }
  };
  check(extremities.head, "head");
  check(extremities.hands[0], "first hand");
  check(extremities.hands[1], "second hand");
  check(extremities.feet[0], "first foot");
  check(extremities.feet[1], "second foot");
  Extremities ordered = extremities;
  // The body's left is +X: the larger x goes first.
  if (rest_vertices(ordered.hands[0], 0) < rest_vertices(ordered.hands[1], 0))
    std::swap(ordered.hands[0], ordered.hands[1]);
  if (rest_vertices(ordered.feet[0], 0) < rest_vertices(ordered.feet[1], 0))
    std::swap(ordered.feet[0], ordered.feet[1]);
  return ordered;
}

}  // namespace humanfit
