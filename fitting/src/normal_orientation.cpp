#include "humanfit/fitting/normal_orientation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <queue>
#include <vector>

#include "humanfit/core/error.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/core/mesh_checks.h"
#include "humanfit/core/mesh_normals.h"
#include "humanfit/core/statistics.h"

namespace humanfit {
namespace {

void requireRows(const Points& matrix, Eigen::Index rows, const std::string& what) {
  if (matrix.rows() != rows) {
    throw Error("normal orientation: " + what + " has " + std::to_string(matrix.rows()) +
                " rows, expected one per point (" + std::to_string(rows) + ")");
  }
}

// Flips normal i when it points against direction (a zero direction leaves it).
int faceDirection(Points& normals, int i, const Eigen::Vector3d& direction) {
  if (normals.row(i).dot(direction) < 0.0) {
    normals.row(i) *= -1.0;
    return 1;
  }
  return 0;
}

// Sorts each adjacency list and drops repeated neighbours.
void sortedUnique(std::vector<std::vector<int>>& adjacency) {
  for (std::vector<int>& list : adjacency) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
}

// Symmetric k-nearest-neighbour adjacency (self excluded).
std::vector<std::vector<int>> neighborGraph(const Points& points, int k) {
  const int n = static_cast<int>(points.rows());
  const KdTree tree(points);
  const NeighborIndices nearest = tree.kNearestAll(points, std::min(n, k + 1));
  std::vector<std::vector<int>> adjacency(n);
  for (int i = 0; i < n; ++i) {
    for (Eigen::Index c = 0; c < nearest.cols(); ++c) {
      const int j = nearest(i, c);
      if (j == i) continue;
      adjacency[i].push_back(j);
      adjacency[j].push_back(i);
    }
  }
  sortedUnique(adjacency);
  return adjacency;
}

// The edges of a triangle mesh on the points (degenerate repeated corners skipped).
std::vector<std::vector<int>> meshGraph(Eigen::Index num_points, const Triangles& faces) {
  requireFaceIndicesInRange(faces, num_points, "normal orientation: ");
  std::vector<std::vector<int>> adjacency(num_points);
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    for (int corner = 0; corner < 3; ++corner) {
      const int a = faces(f, corner), b = faces(f, (corner + 1) % 3);
      if (a == b) continue;
      adjacency[a].push_back(b);
      adjacency[b].push_back(a);
    }
  }
  sortedUnique(adjacency);
  return adjacency;
}

// Hoppe's cost 1 - |n_i . n_j| plus how much the edge runs along the normals,
// (|n_i . e| + |n_j . e|) / 2 with e the unit edge direction: an edge across a thin gap
// (between fingers, between the legs) joins nearly parallel normals, so Hoppe's cost alone
// would prefer it, but it runs along them and would carry the sign to the wrong side.
double edgeCost(const Points& points, const Points& normals, int i, int j) {
  const Eigen::RowVector3d edge = (points.row(j) - points.row(i)).normalized();
  return 1.0 - std::abs(normals.row(i).dot(normals.row(j))) +
         0.5 * (std::abs(normals.row(i).dot(edge)) + std::abs(normals.row(j).dot(edge)));
}

// The connected component of seed (breadth first), marking component_of.
std::vector<int> component(const std::vector<std::vector<int>>& adjacency, int seed, int label,
                           std::vector<int>& component_of) {
  std::vector<int> members = {seed};
  component_of[seed] = label;
  for (std::size_t head = 0; head < members.size(); ++head) {
    for (int j : adjacency[members[head]]) {
      if (component_of[j] < 0) {
        component_of[j] = label;
        members.push_back(j);
      }
    }
  }
  return members;
}

// Majority consistency sweeps after the tree (iterated conditional modes on the graph):
// point i flips when the neighbours whose sign disagrees with it outweigh those that agree,
// an edge weighing |n_i . n_j| (1 - (|n_i . e| + |n_j . e|) / 2) like the tree's cost.
// A single tree edge across a gap narrower than the spacing flips a whole patch; the
// patch's border with its own sheet then has many disagreeing graph edges, so the sweeps
// erode the wrong patch from there. Stops when a sweep flips nothing (at most 100 sweeps).
void consistencySweeps(const std::vector<std::vector<int>>& adjacency, const Points& points, Points& normals) {
  const int n = static_cast<int>(points.rows());
  // The weights do not depend on the signs, and a flip only negates cosines: each edge's
  // weight and cosine sign are taken once, the sweeps then track the flips.
  std::vector<int> offsets(n + 1, 0);
  for (int i = 0; i < n; ++i) offsets[i + 1] = offsets[i] + static_cast<int>(adjacency[i].size());
  std::vector<int> other(offsets[n]);
  std::vector<double> weight(offsets[n]);
  std::vector<signed char> sign(offsets[n]);
  for (int i = 0; i < n; ++i) {
    for (int e = offsets[i]; e < offsets[i + 1]; ++e) {
      const int j = adjacency[i][e - offsets[i]];
      const double cosine = normals.row(i).dot(normals.row(j));
      const Eigen::RowVector3d edge = (points.row(j) - points.row(i)).normalized();
      other[e] = j;
      weight[e] =
          std::abs(cosine) * (1.0 - 0.5 * (std::abs(normals.row(i).dot(edge)) + std::abs(normals.row(j).dot(edge))));
      sign[e] = cosine < 0.0 ? -1 : 1;
    }
  }
  std::vector<signed char> flipped(n, 1);  // -1 once the point has flipped an odd number of times
  for (int sweep = 0; sweep < 100; ++sweep) {
    int changes = 0;
    for (int i = 0; i < n; ++i) {
      double agree = 0.0, disagree = 0.0;
      for (int e = offsets[i]; e < offsets[i + 1]; ++e) {
        (sign[e] * flipped[i] * flipped[other[e]] < 0 ? disagree : agree) += weight[e];
      }
      if (disagree > agree) {
        flipped[i] = static_cast<signed char>(-flipped[i]);
        ++changes;
      }
    }
    if (changes == 0) break;
  }
  for (int i = 0; i < n; ++i) {
    if (flipped[i] < 0) normals.row(i) *= -1.0;
  }
}

// Point i's local geometry in the graph: the median distance to its neighbours (its spacing)
// and the mean of |n_i . (p_j - p_i)| / |p_j - p_i|, the sine of their elevation above the
// plane through p_i with normal n_i (small on the surface; large at a point off it whose
// normal was fitted to a neighbourhood it does not lie on).
struct LocalGeometry {
  double spacing = 0.0;
  double off_plane = 1.0;
};

LocalGeometry localGeometry(const Points& points, const Points& normals, const std::vector<int>& neighbours, int i) {
  std::vector<double> distances;
  double elevation = 0.0;
  for (int j : neighbours) {
    const Eigen::RowVector3d offset = points.row(j) - points.row(i);
    const double length = offset.norm();
    if (length == 0.0) continue;
    distances.push_back(length);
    elevation += std::abs(normals.row(i).dot(offset)) / length;
  }
  if (distances.empty()) return {};
  return {median(distances), elevation / static_cast<double>(distances.size())};
}

// The point whose normal, turned away from the centroid c, gives the component its sign: the
// farthest from c among the points on the surface, where outward is unambiguous. On a closed
// smooth surface the farthest point's normal is parallel to p - c; on a scan the points
// farthest from c are often outliers with normals of no meaning, whose sign would be a coin
// toss. A point counts as on the surface when its spacing is at most twice the component's
// median spacing (outliers are sparse), its neighbours lie near its tangent plane (off_plane
// at most the component's median) and its normal is within 30 degrees of p - c. When no
// point qualifies, the farthest point.
int signSeed(const Points& points, const Points& normals, const std::vector<std::vector<int>>& adjacency,
             const std::vector<int>& members, const Eigen::Vector3d& centroid) {
  std::vector<double> spacings(members.size()), off_planes(members.size());
  for (std::size_t m = 0; m < members.size(); ++m) {
    const LocalGeometry local = localGeometry(points, normals, adjacency[members[m]], members[m]);
    spacings[m] = local.spacing;
    off_planes[m] = local.off_plane;
  }
  const double max_spacing = 2.0 * median(spacings);
  const double max_off_plane = median(off_planes);
  const double min_cosine = std::cos(30.0 * M_PI / 180.0);
  int farthest = members.front(), farthest_on_surface = -1;
  double farthest_distance = -1.0, farthest_on_surface_distance = -1.0;
  for (std::size_t m = 0; m < members.size(); ++m) {
    const int i = members[m];
    const Eigen::Vector3d away = points.row(i).transpose() - centroid;
    const double distance = away.norm();
    if (distance > farthest_distance) {
      farthest_distance = distance;
      farthest = i;
    }
    const double normal_length = normals.row(i).norm();
    const bool on_surface = normal_length > 0.0 && spacings[m] <= max_spacing && off_planes[m] <= max_off_plane &&
                            std::abs(normals.row(i).dot(away)) >= min_cosine * distance * normal_length;
    if (on_surface && distance > farthest_on_surface_distance) {
      farthest_on_surface_distance = distance;
      farthest_on_surface = i;
    }
  }
  return farthest_on_surface >= 0 ? farthest_on_surface : farthest;
}

// A single view sees only surfaces that face the camera, so its normals point, on the whole,
// one way, and so must those of its every component; a component's own seed cannot tell
// (outward is ambiguous on an open patch). When the largest component's |mean normal| is
// above one_sided_mean, each other component turns to agree with that mean direction m:
// sum_i n_i . m >= 0. A closed surface's mean normal is near zero, which leaves it be.
void alignWithOneSidedLargest(const std::vector<std::vector<int>>& components, double one_sided_mean, Points& normals) {
  if (components.size() < 2) return;
  const auto largest = std::max_element(components.begin(), components.end(),
                                        [](const auto& a, const auto& b) { return a.size() < b.size(); });
  Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
  for (int i : *largest) mean += normals.row(i).normalized();
  mean /= static_cast<double>(largest->size());
  if (mean.norm() <= one_sided_mean) return;
  for (const std::vector<int>& members : components) {
    double agreement = 0.0;
    for (int i : members) agreement += normals.row(i).dot(mean);
    if (agreement < 0.0) {
      for (int i : members) normals.row(i) *= -1.0;
    }
  }
}

// The minimum spanning forest of the graph under edgeCost (Kruskal: the edges by
// ascending cost, ties by their ends, joined by union-find), as adjacency lists.
std::vector<std::vector<int>> minimumSpanningForest(const Points& points, const Points& normals,
                                                    const std::vector<std::vector<int>>& adjacency) {
  struct Edge {
    double cost;
    int i, j;
    bool operator<(const Edge& other) const {
      return cost != other.cost ? cost < other.cost : (i != other.i ? i < other.i : j < other.j);
    }
  };
  const int n = static_cast<int>(points.rows());
  std::vector<Edge> edges;
  for (int i = 0; i < n; ++i) {
    for (int j : adjacency[i]) {
      if (i < j) edges.push_back({edgeCost(points, normals, i, j), i, j});
    }
  }
  std::sort(edges.begin(), edges.end());
  std::vector<int> root(n);
  for (int i = 0; i < n; ++i) root[i] = i;
  const auto find = [&root](int i) {
    while (root[i] != i) i = root[i] = root[root[i]];  // path halving
    return i;
  };
  std::vector<std::vector<int>> forest(n);
  for (const Edge& edge : edges) {
    const int a = find(edge.i), b = find(edge.j);
    if (a == b) continue;
    root[a] = b;
    forest[edge.i].push_back(edge.j);
    forest[edge.j].push_back(edge.i);
  }
  return forest;
}

// Makes the signs of normals consistent along a minimum spanning tree of the graph, one
// tree per connected component, each seeded outward at signSeed: each point takes the sign
// of its parent on the tree's path from the seed.
void orientAlongTree(const Points& points, Points& normals, const std::vector<std::vector<int>>& adjacency, bool sweeps,
                     double one_sided_mean, int& num_components) {
  const int n = static_cast<int>(points.rows());
  const std::vector<std::vector<int>> forest = minimumSpanningForest(points, normals, adjacency);
  std::vector<int> component_of(n, -1);
  std::vector<char> reached(n, 0);
  std::vector<std::vector<int>> components;
  for (int start = 0; start < n; ++start) {
    if (component_of[start] >= 0) continue;
    components.push_back(component(adjacency, start, static_cast<int>(components.size()), component_of));
    const std::vector<int>& members = components.back();
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int i : members) centroid += points.row(i).transpose();
    centroid /= static_cast<double>(members.size());
    const int seed = signSeed(points, normals, adjacency, members, centroid);
    faceDirection(normals, seed, points.row(seed).transpose() - centroid);
    std::vector<int> order = {seed};
    reached[seed] = 1;
    for (std::size_t head = 0; head < order.size(); ++head) {
      const int parent = order[head];
      for (int child : forest[parent]) {
        if (reached[child]) continue;
        reached[child] = 1;
        faceDirection(normals, child, normals.row(parent).transpose());
        order.push_back(child);
      }
    }
  }
  if (sweeps) consistencySweeps(adjacency, points, normals);
  alignWithOneSidedLargest(components, one_sided_mean, normals);
  num_components = static_cast<int>(components.size());
}

}  // namespace

std::string NormalOrientationSummary::oneLine() const {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "oriented normals: %d flipped, %d connected components%s", num_flipped,
                num_components, mesh_edges ? " (over the mesh's edges)" : "");
  return buffer;
}

NormalOrientationSummary orientNormals(const Points& points, Points& normals, const NormalOrientationOptions& options) {
  validateNormalOrientationOptions(options);
  const Eigen::Index n = points.rows();
  requireRows(normals, n, "the normals matrix");
  NormalOrientationSummary summary;
  switch (options.method) {
    case OrientationMethod::MinimumSpanningTree:
      if (n > 0) {
        const Points input = normals;
        if (options.faces.rows() > 0) {
          // Over a mesh, the tree orients the mesh's own vertex normals (of its faces wound
          // consistently), which are right wherever the faces are (an estimated normal is a
          // wrong line where its neighbourhood spans two parts, as behind the ears, and there
          // passes on a random sign); each normal then takes its vertex's side.
          const std::vector<std::vector<int>> adjacency = meshGraph(n, options.faces);
          Points guides = vertexNormals(points, consistentlyWoundFaces(options.faces));
          orientAlongTree(points, guides, adjacency, options.consistency_sweeps, options.one_sided_mean,
                          summary.num_components);
          for (Eigen::Index i = 0; i < n; ++i) faceDirection(normals, static_cast<int>(i), guides.row(i).transpose());
          summary.mesh_edges = true;
        } else {
          orientAlongTree(points, normals, neighborGraph(points, options.k), options.consistency_sweeps,
                          options.one_sided_mean, summary.num_components);
        }
        summary.num_flipped = static_cast<int>((normals.cwiseProduct(input).rowwise().sum().array() < 0.0).count());
      }
      break;
    case OrientationMethod::Viewpoint:
      for (int i = 0; i < n; ++i) {
        summary.num_flipped += faceDirection(normals, i, options.viewpoint - points.row(i).transpose());
      }
      break;
    case OrientationMethod::SensorPositions:
      requireRows(options.sensor_positions, n, "the sensor positions matrix");
      for (int i = 0; i < n; ++i) {
        summary.num_flipped += faceDirection(normals, i, (options.sensor_positions.row(i) - points.row(i)).transpose());
      }
      break;
    case OrientationMethod::Keep:
      requireRows(options.reference_normals, n, "the reference normals matrix");
      for (int i = 0; i < n; ++i)
        summary.num_flipped += faceDirection(normals, i, options.reference_normals.row(i).transpose());
      break;
  }
  return summary;
}

Triangles consistentlyWoundFaces(const Triangles& faces) {
  struct HalfEdge {
    std::pair<int, int> edge;  // (smaller, larger) vertex
    int face;
    bool ascending;  // the face runs the edge from the smaller vertex to the larger
  };
  std::vector<HalfEdge> half_edges;
  half_edges.reserve(3 * faces.rows());
  for (int f = 0; f < static_cast<int>(faces.rows()); ++f) {
    for (int corner = 0; corner < 3; ++corner) {
      const int a = faces(f, corner), b = faces(f, (corner + 1) % 3);
      if (a != b) half_edges.push_back({{std::min(a, b), std::max(a, b)}, f, a < b});
    }
  }
  std::sort(half_edges.begin(), half_edges.end(), [](const HalfEdge& x, const HalfEdge& y) { return x.edge < y.edge; });
  std::vector<std::vector<std::pair<int, bool>>> across(faces.rows());  // (neighbour, same direction)
  for (std::size_t h = 0; h + 1 < half_edges.size(); ++h) {
    const HalfEdge& x = half_edges[h];
    const HalfEdge& y = half_edges[h + 1];
    const bool shared_by_two = x.edge == y.edge && (h == 0 || half_edges[h - 1].edge != x.edge) &&
                               (h + 2 == half_edges.size() || half_edges[h + 2].edge != x.edge);
    if (!shared_by_two || x.face == y.face) continue;
    across[x.face].push_back({y.face, x.ascending == y.ascending});
    across[y.face].push_back({x.face, x.ascending == y.ascending});
  }
  std::vector<signed char> turned(faces.rows(), -1);  // -1: not reached
  for (int start = 0; start < static_cast<int>(faces.rows()); ++start) {
    if (turned[start] >= 0) continue;
    turned[start] = 0;
    std::vector<int> queue = {start};
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const int f = queue[head];
      for (const auto& [g, same_direction] : across[f]) {
        if (turned[g] >= 0) continue;
        turned[g] = static_cast<signed char>(turned[f] != same_direction);
        queue.push_back(g);
      }
    }
  }
  Triangles wound = faces;
  for (Eigen::Index f = 0; f < wound.rows(); ++f) {
    if (turned[f]) std::swap(wound(f, 1), wound(f, 2));
  }
  return wound;
}

}  // namespace humanfit
