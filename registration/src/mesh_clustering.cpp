// Vertex clustering of a large mesh before its decimation (scan_preprocessing_internal.h):
// seeds spread evenly over the surface, regions grown from them along the mesh's edges,
// and the dual triangulation of the regions (Valette and Chassery 2004, "Approximated
// Centroidal Voronoi Diagrams for Uniform Polygonal Mesh Coarsening", section 4: a face
// whose three corners lie in three regions gives a triangle of those regions).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <unordered_map>
#include <utility>
#include <vector>

#include "humanfit/core/internal/edge_graph.h"
#include "humanfit/core/mesh_area.h"
#include "scan_preprocessing_internal.h"

namespace humanfit::preprocessing {

std::vector<int> spacedSeeds(const Points& vertices, double radius) {
  const auto cellOf = [radius](const Eigen::RowVector3d& p) {
    return std::array<std::int64_t, 3>{static_cast<std::int64_t>(std::floor(p.x() / radius)),
                                       static_cast<std::int64_t>(std::floor(p.y() / radius)),
                                       static_cast<std::int64_t>(std::floor(p.z() / radius))};
  };
  const auto key = [](std::int64_t x, std::int64_t y, std::int64_t z) {
    return (x & 0x1FFFFF) | ((y & 0x1FFFFF) << 21) | ((z & 0x1FFFFF) << 42);
  };
  std::unordered_map<std::int64_t, std::vector<int>> grid;
  std::vector<int> seeds;
  const double squared_radius = radius * radius;
  for (Eigen::Index v = 0; v < vertices.rows(); ++v) {
    const Eigen::RowVector3d p = vertices.row(v);
    const auto cell = cellOf(p);
    bool covered = false;
    for (int dx = -1; dx <= 1 && !covered; ++dx) {
      for (int dy = -1; dy <= 1 && !covered; ++dy) {
        for (int dz = -1; dz <= 1 && !covered; ++dz) {
          const auto found = grid.find(key(cell[0] + dx, cell[1] + dy, cell[2] + dz));
          if (found == grid.end()) continue;
          for (int seed : found->second) {
            if ((vertices.row(seed) - p).squaredNorm() < squared_radius) {
              covered = true;
              break;
            }
          }
        }
      }
    }
    if (covered) continue;
    grid[key(cell[0], cell[1], cell[2])].push_back(static_cast<int>(v));
    seeds.push_back(static_cast<int>(v));
  }
  return seeds;
}

double seedSpacing(double area, int count) { return std::sqrt(0.38 * area / std::max(1, count)); }

namespace {

// Region of every vertex: the seed nearest along the mesh's edges (Dijkstra from all seeds
// at once). A vertex no seed reaches (its piece of the mesh has none) seeds a region of
// its own, appended to `seeds`.
std::vector<int> growRegions(const internal::Graph& graph, std::vector<int>& seeds) {
  const int n = graph.numVertices();
  std::vector<int> region(n, -1);
  std::vector<double> distance(n, std::numeric_limits<double>::infinity());
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  const auto addSeed = [&](int v, int label) {
    region[v] = label;
    distance[v] = 0.0;
    queue.emplace(0.0, v);
  };
  const auto grow = [&] {
    while (!queue.empty()) {
      const auto [d, v] = queue.top();
      queue.pop();
      if (d > distance[v]) continue;
      for (int e = graph.offsets[v]; e < graph.offsets[v + 1]; ++e) {
        const int w = graph.neighbors[e];
        const double through = d + graph.lengths[e];
        if (through < distance[w]) {
          distance[w] = through;
          region[w] = region[v];
          queue.emplace(through, w);
        }
      }
    }
  };
  for (std::size_t s = 0; s < seeds.size(); ++s) addSeed(seeds[s], static_cast<int>(s));
  grow();
  for (int v = 0; v < n; ++v) {
    if (region[v] >= 0) continue;
    seeds.push_back(v);
    addSeed(v, static_cast<int>(seeds.size()) - 1);
    grow();
  }
  return region;
}

}  // namespace

DecimatedMesh clusterMesh(const TriangleMesh& mesh, int target_vertices) {
  // Fewer seeds where the mesh's edges are longer than the spacing: only vertices can be seeds.
  std::vector<int> seeds = spacedSeeds(mesh.vertices, seedSpacing(surfaceArea(mesh), target_vertices));
  const std::vector<int> region = growRegions(internal::meshGraph(mesh), seeds);

  // One triangle per triple of regions meeting at a face, in the face's winding, started
  // at its smallest region so that repeats compare equal.
  std::vector<std::array<int, 3>> triangles;
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    std::array<int, 3> t = {region[mesh.faces(f, 0)], region[mesh.faces(f, 1)], region[mesh.faces(f, 2)]};
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    triangles.push_back(t);
  }
  std::sort(triangles.begin(), triangles.end());
  triangles.erase(std::unique(triangles.begin(), triangles.end()), triangles.end());

  DecimatedMesh clustered;
  clustered.original = Eigen::Map<const Eigen::VectorXi>(seeds.data(), static_cast<Eigen::Index>(seeds.size()));
  clustered.mesh.vertices.resize(static_cast<Eigen::Index>(seeds.size()), 3);
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    clustered.mesh.vertices.row(static_cast<Eigen::Index>(s)) = mesh.vertices.row(seeds[s]);
  }
  clustered.mesh.faces.resize(static_cast<Eigen::Index>(triangles.size()), 3);
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) clustered.mesh.faces(static_cast<Eigen::Index>(t), k) = triangles[t][k];
  }
  return clustered;
}

}  // namespace humanfit::preprocessing
