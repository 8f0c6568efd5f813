// Loop subdivision through OpenMesh's uniform Loop subdivider (see loop_subdivision.h).
#include "humanfit/registration/loop_subdivision.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/LoopT.hh>
#include <algorithm>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "humanfit/core/error.h"
#include "humanfit/core/mesh_checks.h"
#include "humanfit/core/mesh_normals.h"

namespace humanfit {
namespace {

struct DoubleTraits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
};
using OpenMeshTriangles = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

void validateMesh(const TriangleMesh& mesh) {
  const std::string where = "loopSubdivide: ";
  if (mesh.numVertices() < 3) {
    throw Error(where + "the mesh needs at least 3 vertices, it has " + std::to_string(mesh.numVertices()));
  }
  if (mesh.numFaces() < 1) throw Error(where + "the mesh has no faces");
  requireValidMesh(mesh, where);
  for (int f = 0; f < mesh.numFaces(); ++f) {
    if (mesh.faces(f, 0) == mesh.faces(f, 1) || mesh.faces(f, 1) == mesh.faces(f, 2) ||
        mesh.faces(f, 0) == mesh.faces(f, 2)) {
      throw Error(where + "face " + std::to_string(f) + " repeats a corner");
    }
  }
}

// Every undirected edge in at most two faces, every directed edge in at most one (else
// OpenMesh refuses the face, printing to stderr: checked here first, with a clear message).
void requireManifoldEdges(const TriangleMesh& mesh) {
  std::unordered_map<uint64_t, int> directed_uses;
  std::unordered_map<uint64_t, int> undirected_uses;
  auto key = [](int a, int b) { return (static_cast<uint64_t>(a) << 32) | static_cast<uint32_t>(b); };
  for (int f = 0; f < mesh.numFaces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.faces(f, k), b = mesh.faces(f, (k + 1) % 3);
      if (++directed_uses[key(a, b)] > 1 || ++undirected_uses[key(std::min(a, b), std::max(a, b))] > 2) {
        throw Error("loopSubdivide: face " + std::to_string(f) + " makes the mesh non-manifold (edge " +
                    std::to_string(a) + "-" + std::to_string(b) +
                    " has more than two faces or two faces of the same orientation); Loop subdivision needs an "
                    "oriented manifold mesh");
      }
    }
  }
}

// One Loop step of a validated mesh.
TriangleMesh subdivideOnce(const TriangleMesh& mesh) {
  OpenMeshTriangles om;
  std::vector<OpenMeshTriangles::VertexHandle> handles(mesh.numVertices());
  for (int v = 0; v < mesh.numVertices(); ++v) {
    handles[v] = om.add_vertex(OpenMeshTriangles::Point(mesh.vertices(v, 0), mesh.vertices(v, 1), mesh.vertices(v, 2)));
  }
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const OpenMeshTriangles::FaceHandle face =
        om.add_face(handles[mesh.faces(f, 0)], handles[mesh.faces(f, 1)], handles[mesh.faces(f, 2)]);
    if (!face.is_valid()) {
      throw Error("loopSubdivide: face " + std::to_string(f) +
                  " makes the mesh non-manifold (a vertex joining separate fans of faces); Loop subdivision "
                  "needs a manifold mesh");
    }
  }
  if (static_cast<int>(om.n_vertices()) != mesh.numVertices()) {
    throw Error("loopSubdivide: OpenMesh duplicated vertices while reading the mesh (non-manifold input)");
  }

  OpenMesh::Subdivider::Uniform::LoopT<OpenMeshTriangles, double> loop;
  loop.attach(om);
  loop(1);
  loop.detach();

  TriangleMesh result;
  result.vertices.resize(static_cast<Eigen::Index>(om.n_vertices()), 3);
  for (const auto vertex : om.vertices()) {
    const OpenMeshTriangles::Point& p = om.point(vertex);
    result.vertices.row(vertex.idx()) << p[0], p[1], p[2];
  }
  result.faces.resize(static_cast<Eigen::Index>(om.n_faces()), 3);
  for (const auto face : om.faces()) {
    int k = 0;
    for (const auto vertex : om.fv_range(face)) result.faces(face.idx(), k++) = vertex.idx();
  }
  return result;
}

}  // namespace

TriangleMesh loopSubdivide(const TriangleMesh& mesh, int levels) {
  if (levels < 0) throw Error("loopSubdivide: levels must be >= 0, got " + std::to_string(levels));
  validateMesh(mesh);
  requireManifoldEdges(mesh);
  TriangleMesh result;
  // One level per call: OpenMesh 9's LoopT asked for 3 steps in one call put vertices of the
  // unit icosahedron up to 1.4 away from three single steps, whereas single steps keep
  // Loop's limit points exactly (loop_subdivision_test.cpp).
  result.vertices = mesh.vertices;
  result.faces = mesh.faces;
  for (int level = 0; level < levels; ++level) result = subdivideOnce(result);
  result.normals = vertexNormals(result.vertices, result.faces);
  return result;
}

}  // namespace humanfit
