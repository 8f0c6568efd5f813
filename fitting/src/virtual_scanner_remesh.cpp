// Remeshing for the virtual scanner: midpoint subdivision, quadric decimation (OpenMesh)
// that never folds a face, then every vertex moved inside one of its source faces.
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <cstdint>
#include <unordered_map>

#include "humanfit/core/error.h"
#include "virtual_scanner_internal.h"

namespace humanfit::virtual_scanner {
namespace {

// The surface is subdivided until it has this many times the target's vertices.
constexpr double kSubdivisionFactor = 1.5;
constexpr double kMaxNormalDeviationDegrees = 45.0;

struct DoubleTraits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
};
using OpenMeshTriangles = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

// A triangulation on the surface: each face lies inside one source face, and each corner
// is given by its barycentric coordinates in that source face.
struct SurfaceTriangulation {
  Triangles faces;                              // over vertices 0..#V-1
  std::vector<int> source_faces;                // per face
  std::vector<Eigen::Matrix3d> corner_weights;  // per face: row k = barycentric of corner k
  int num_vertices = 0;
};

SurfaceTriangulation initialTriangulation(const TriangleMesh& surface) {
  SurfaceTriangulation triangulation;
  triangulation.faces = surface.faces;
  triangulation.num_vertices = surface.numVertices();
  triangulation.source_faces.resize(surface.numFaces());
  triangulation.corner_weights.assign(surface.numFaces(), Eigen::Matrix3d::Identity());
  for (int f = 0; f < surface.numFaces(); ++f) triangulation.source_faces[f] = f;
  return triangulation;
}

// Splits every face into four at its edge midpoints (which lie on the same source face).
SurfaceTriangulation subdivideAtMidpoints(const SurfaceTriangulation& coarse) {
  SurfaceTriangulation fine;
  fine.num_vertices = coarse.num_vertices;
  std::unordered_map<uint64_t, int> midpoints;
  auto midpoint = [&](int a, int b) {
    const uint64_t key = (static_cast<uint64_t>(std::min(a, b)) << 32) | static_cast<uint32_t>(std::max(a, b));
    const auto [entry, inserted] = midpoints.emplace(key, fine.num_vertices);
    if (inserted) ++fine.num_vertices;
    return entry->second;
  };
  const int num_faces = static_cast<int>(coarse.faces.rows());
  fine.faces.resize(4 * num_faces, 3);
  fine.source_faces.reserve(4 * num_faces);
  fine.corner_weights.reserve(4 * num_faces);
  for (int f = 0; f < num_faces; ++f) {
    const Eigen::Vector3i corner = coarse.faces.row(f).transpose();
    const Eigen::Matrix3d& weights = coarse.corner_weights[f];
    const int middle[3] = {midpoint(corner[0], corner[1]), midpoint(corner[1], corner[2]),
                           midpoint(corner[2], corner[0])};
    Eigen::Matrix3d middle_weights;
    for (int k = 0; k < 3; ++k) middle_weights.row(k) = 0.5 * (weights.row(k) + weights.row((k + 1) % 3));
    // Corner triangles (corner k, middle k, middle k-1) and the central one.
    for (int k = 0; k < 3; ++k) {
      const int previous = (k + 2) % 3;
      const int row = 4 * f + k;
      fine.faces.row(row) << corner[k], middle[k], middle[previous];
      Eigen::Matrix3d child;
      child << weights.row(k), middle_weights.row(k), middle_weights.row(previous);
      fine.corner_weights.push_back(child);
      fine.source_faces.push_back(coarse.source_faces[f]);
    }
    fine.faces.row(4 * f + 3) << middle[0], middle[1], middle[2];
    fine.corner_weights.push_back(middle_weights);
    fine.source_faces.push_back(coarse.source_faces[f]);
  }
  return fine;
}

}  // namespace

Remeshed remeshSurface(const TriangleMesh& surface, const SurfaceGeometry& geometry, const VirtualScanOptions& options,
                       Random& random) {
  SurfaceTriangulation triangulation = initialTriangulation(surface);
  // Decimation needs more vertices than the target, and keeps only some of them.
  while (triangulation.num_vertices < kSubdivisionFactor * options.remesh_vertices) {
    triangulation = subdivideAtMidpoints(triangulation);
  }

  // One source point per vertex (from the last face that uses it) and its position.
  std::vector<int> vertex_source_face(triangulation.num_vertices, -1);
  std::vector<Eigen::Vector3d> vertex_weights(triangulation.num_vertices);
  for (int f = 0; f < triangulation.faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      vertex_source_face[triangulation.faces(f, k)] = triangulation.source_faces[f];
      vertex_weights[triangulation.faces(f, k)] = triangulation.corner_weights[f].row(k).transpose();
    }
  }

  OpenMeshTriangles mesh;
  OpenMesh::VPropHandleT<int> original_index;
  mesh.add_property(original_index);
  std::vector<OpenMeshTriangles::VertexHandle> handles(triangulation.num_vertices);
  for (int v = 0; v < triangulation.num_vertices; ++v) {
    if (vertex_source_face[v] < 0) continue;  // unused by every face
    const Eigen::Vector3d point = barycentricPoint(surface, vertex_source_face[v], vertex_weights[v]);
    handles[v] = mesh.add_vertex(OpenMeshTriangles::Point(point.x(), point.y(), point.z()));
    mesh.property(original_index, handles[v]) = v;
  }
  for (int f = 0; f < triangulation.faces.rows(); ++f) {
    // Faces OpenMesh refuses (non-manifold configurations) are left out of the remesh.
    mesh.add_face(handles[triangulation.faces(f, 0)], handles[triangulation.faces(f, 1)],
                  handles[triangulation.faces(f, 2)]);
  }

  mesh.request_vertex_status();
  mesh.request_edge_status();
  mesh.request_face_status();
  mesh.request_face_normals();
  mesh.update_face_normals();
  using Decimater = OpenMesh::Decimater::DecimaterT<OpenMeshTriangles>;
  Decimater decimater(mesh);
  OpenMesh::Decimater::ModQuadricT<OpenMeshTriangles>::Handle quadric;
  OpenMesh::Decimater::ModNormalFlippingT<OpenMeshTriangles>::Handle normal_flipping;
  decimater.add(quadric);
  decimater.add(normal_flipping);
  decimater.module(quadric).unset_max_err();
  // No collapse may turn a face's normal by more than this (keeps the surface from folding).
  decimater.module(normal_flipping).set_max_normal_deviation(kMaxNormalDeviationDegrees);
  if (!decimater.initialize()) throw Error("virtual scanner: the OpenMesh decimater could not be initialised");
  decimater.decimate_to(static_cast<size_t>(options.remesh_vertices));
  mesh.garbage_collection();

  // Drop vertices left without faces, then move each vertex into its source face:
  // b' = (1 - t) b + t u, u uniform in the face, t in [0.05, 0.25], so every weight is
  // positive and no vertex stays on an edge or vertex of the surface.
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<int> new_index(mesh.n_vertices(), -1);
  Remeshed remeshed;
  for (const auto vertex : mesh.vertices()) {
    if (mesh.is_isolated(vertex)) continue;
    new_index[vertex.idx()] = static_cast<int>(remeshed.vertices.faces.size());
    const int original = mesh.property(original_index, vertex);
    const int face = vertex_source_face[original];
    const double root = std::sqrt(uniform(random));
    const double r2 = uniform(random);
    const Eigen::Vector3d inside(1.0 - root, root * (1.0 - r2), root * r2);
    const double t = 0.05 + 0.2 * uniform(random);
    remeshed.vertices.faces.push_back(face);
    remeshed.vertices.barycentric.push_back((1.0 - t) * vertex_weights[original] + t * inside);
    remeshed.vertices.directions.push_back(geometry.face_normals.row(face).transpose());
  }
  remeshed.faces.resize(mesh.n_faces(), 3);
  int row = 0;
  for (const auto face : mesh.faces()) {
    int k = 0;
    for (const auto vertex : face.vertices()) remeshed.faces(row, k++) = new_index[vertex.idx()];
    ++row;
  }
  return remeshed;
}

}  // namespace humanfit::virtual_scanner
