// The working shape of preprocessScan: quadric decimation of a mesh (OpenMesh; Garland and
// Heckbert 1997, "Surface simplification using quadric error metrics") and farthest-point
// sampling of a point cloud (Eldar, Lindenbaum, Porat and Zeevi 1997).
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

#include "humanfit/core/error.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/registration/scan_preprocessing.h"
#include "scan_preprocessing_internal.h"

namespace humanfit::preprocessing {
namespace {

struct DoubleTraits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
};
using OpenMeshTriangles = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

// OpenMesh reports each face it refuses ("PolyMeshT::add_face: complex edge") on its
// global error stream; library code never prints, and the refusals are counted instead.
class QuietOpenMeshErrors {
 public:
  QuietOpenMeshErrors() : was_enabled_(omerr().is_enabled()) { omerr().disable(); }
  ~QuietOpenMeshErrors() {
    if (was_enabled_) omerr().enable();
  }
  QuietOpenMeshErrors(const QuietOpenMeshErrors&) = delete;
  QuietOpenMeshErrors& operator=(const QuietOpenMeshErrors&) = delete;

 private:
  bool was_enabled_;
};

}  // namespace

DecimatedMesh decimateMesh(const TriangleMesh& input, int target_vertices, double max_normal_deviation_degrees) {
  OpenMeshTriangles mesh;
  OpenMesh::VPropHandleT<int> original_index;
  mesh.add_property(original_index);
  std::vector<OpenMeshTriangles::VertexHandle> handles(input.numVertices());
  for (int v = 0; v < input.numVertices(); ++v) {
    handles[v] =
        mesh.add_vertex(OpenMeshTriangles::Point(input.vertices(v, 0), input.vertices(v, 1), input.vertices(v, 2)));
    mesh.property(original_index, handles[v]) = v;
  }
  DecimatedMesh result;
  const QuietOpenMeshErrors quiet;
  for (int f = 0; f < input.numFaces(); ++f) {
    const auto face = mesh.add_face(handles[input.faces(f, 0)], handles[input.faces(f, 1)], handles[input.faces(f, 2)]);
    if (!face.is_valid()) ++result.refused_faces;  // a non-manifold configuration
  }
  // Vertices left without faces (all their faces refused) do not count towards the target.
  mesh.request_vertex_status();
  mesh.request_edge_status();
  mesh.request_face_status();
  for (const auto vertex : mesh.vertices()) {
    if (mesh.is_isolated(vertex)) mesh.delete_vertex(vertex, false);
  }
  mesh.garbage_collection();

  mesh.request_face_normals();
  mesh.update_face_normals();
  using Decimater = OpenMesh::Decimater::DecimaterT<OpenMeshTriangles>;
  Decimater decimater(mesh);
  OpenMesh::Decimater::ModQuadricT<OpenMeshTriangles>::Handle quadric;
  OpenMesh::Decimater::ModNormalFlippingT<OpenMeshTriangles>::Handle normal_flipping;
  decimater.add(quadric);
  decimater.add(normal_flipping);
  decimater.module(quadric).unset_max_err();
  decimater.module(normal_flipping).set_max_normal_deviation(max_normal_deviation_degrees);
  if (!decimater.initialize()) throw Error("preprocessScan: the OpenMesh decimater could not be initialised");
  decimater.decimate_to(static_cast<size_t>(target_vertices));
  mesh.garbage_collection();

  std::vector<int> new_index(mesh.n_vertices(), -1);
  std::vector<int> original;
  for (const auto vertex : mesh.vertices()) {
    if (mesh.is_isolated(vertex)) continue;
    new_index[vertex.idx()] = static_cast<int>(original.size());
    original.push_back(mesh.property(original_index, vertex));
  }
  result.original = Eigen::Map<const Eigen::VectorXi>(original.data(), static_cast<int>(original.size()));
  result.mesh.vertices.resize(static_cast<int>(original.size()), 3);
  for (std::size_t v = 0; v < original.size(); ++v) {
    // Collapses keep one endpoint where it is, so every remaining vertex is an input vertex.
    result.mesh.vertices.row(static_cast<int>(v)) = input.vertices.row(original[v]);
  }
  result.mesh.faces.resize(static_cast<int>(mesh.n_faces()), 3);
  int row = 0;
  for (const auto face : mesh.faces()) {
    int k = 0;
    for (const auto vertex : face.vertices()) result.mesh.faces(row, k++) = new_index[vertex.idx()];
    ++row;
  }
  return result;
}

Eigen::VectorXi thinnedFarthestPointSample(const Points& points, int count, int thinned_points, int* kept_points) {
  // A body's area is about 0.65 height^2 (1.8 m^2 at 1.66 m); a partial scan has less, and
  // gets a smaller spacing until the thinned points are enough.
  const double height = principalHeight(points);
  double radius = seedSpacing(0.65 * height * height, thinned_points);
  for (int attempt = 0; attempt < 4 && radius > 0; ++attempt) {
    const std::vector<int> kept = spacedSeeds(points, radius);
    if (2 * static_cast<int>(kept.size()) >= 3 * count) {
      *kept_points = static_cast<int>(kept.size());
      Points thinned(static_cast<Eigen::Index>(kept.size()), 3);
      for (std::size_t k = 0; k < kept.size(); ++k) thinned.row(static_cast<Eigen::Index>(k)) = points.row(kept[k]);
      Eigen::VectorXi samples = farthestPointSample(thinned, count);
      for (int& sample : samples) sample = kept[sample];
      return samples;
    }
    radius *= std::sqrt(static_cast<double>(std::max<std::size_t>(kept.size(), 1)) / thinned_points);
  }
  *kept_points = 0;  // not thinned
  return farthestPointSample(points, count);
}

Eigen::VectorXi farthestPointSample(const Points& points, int count) {
  const int n = static_cast<int>(points.rows());
  count = std::min(count, n);
  Eigen::VectorXi samples(count);
  if (count == 0) return samples;
  const Eigen::RowVector3d centroid = points.colwise().mean();
  int first = 0;
  (points.rowwise() - centroid).rowwise().squaredNorm().maxCoeff(&first);

  // distance[i]: from point i to the nearest sample so far. The heap holds (distance, i)
  // entries, stale ones (distance since lowered) skipped when they surface.
  std::vector<double> distance(n);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry> heap;
  for (int i = 0; i < n; ++i) {
    distance[i] = (points.row(i) - points.row(first)).norm();
    heap.emplace(distance[i], i);
  }
  samples[0] = first;
  const KdTree tree(points);
  std::vector<int> indices;
  std::vector<double> squared;
  for (int s = 1; s < count; ++s) {
    while (heap.top().first != distance[heap.top().second]) heap.pop();
    const auto [largest, next] = heap.top();
    heap.pop();
    samples[s] = next;
    distance[next] = 0.0;
    // Only points closer to the new sample than `largest` can get nearer to the sample set.
    tree.radiusSearch(points.row(next).transpose(), largest, indices, squared);
    for (std::size_t k = 0; k < indices.size(); ++k) {
      const double d = std::sqrt(squared[k]);
      if (d < distance[indices[k]]) {
        distance[indices[k]] = d;
        heap.emplace(d, indices[k]);
      }
    }
  }
  return samples;
}

}  // namespace humanfit::preprocessing
