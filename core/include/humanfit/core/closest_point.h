#pragma once
// Closest points on triangles and on triangle meshes.
//
// closestPointOnTriangle is the exact point-triangle projection of Ericson, Real-Time
// Collision Detection (2005), section 5.1.5. MeshClosestPoint answers the same question
// for a whole mesh with a bounding-volume hierarchy of axis-aligned boxes (median split,
// nearest-first branch and bound), and can follow a mesh whose vertices move.

#include <humanfit/core/mesh.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace humanfit {

// The point of a triangle closest to p (inclusive of edges and vertices).
// Inputs:
//   p        query point
//   a, b, c  triangle corners; the triangle may be degenerate (collinear corners or
//            repeated corners), in which case it is treated as the segments between them
// Output:
//   barycentric  (optional) weights (wa, wb, wc), each in [0, 1], summing to 1, with
//                result = wa * a + wb * b + wc * c
// Returns the closest point.
Eigen::Vector3d closestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c, Eigen::Vector3d* barycentric = nullptr);

// A point on a mesh surface.
struct SurfacePoint {
  int face = -1;                                          // row of the mesh's faces
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();  // weights of the face's corners 0, 1, 2
  Eigen::Vector3d point = Eigen::Vector3d::Zero();        // the position on the face
  double squared_distance = 0.0;                          // from the query, square metres
};

// Closest-point queries on one triangle mesh.
// Queries are const and safe to run from several threads at once; update() must not
// run at the same time as queries. The object keeps its own copy of the faces and
// vertex positions, so the mesh it was built from may change or go away.
class MeshClosestPoint {
 public:
  // Inputs:
  //   mesh  vertices #V by 3 (finite), faces #F by 3 with indices in [0, #V), #F >= 1.
  //         Degenerate faces are allowed. Normals and colours are ignored.
  // Throws humanfit::Error on an empty mesh, a face index out of range or a non-finite
  // vertex (naming the face / vertex).
  explicit MeshClosestPoint(const TriangleMesh& mesh);
  ~MeshClosestPoint();
  MeshClosestPoint(MeshClosestPoint&&) noexcept;
  MeshClosestPoint& operator=(MeshClosestPoint&&) noexcept;
  MeshClosestPoint(const MeshClosestPoint&) = delete;
  MeshClosestPoint& operator=(const MeshClosestPoint&) = delete;

  int numVertices() const;
  int numFaces() const;

  // Moves the mesh to new vertex positions (same faces). Refits the boxes of the
  // hierarchy in O(#F); when the motion has made the boxes markedly looser (their summed
  // surface area relative to the root box's grew by more than half since the last
  // build) the hierarchy is rebuilt instead, in O(#F log #F). Results are exact either
  // way; only the query speed depends on the boxes.
  // Inputs:
  //   vertices  #V by 3, finite, same #V as at construction
  // Throws humanfit::Error on a different vertex count or a non-finite vertex.
  void update(const Points& vertices);

  // The closest point of the mesh surface to query. On ties (a point on a shared edge)
  // any of the faces involved may be returned. Throws humanfit::Error on a non-finite query.
  SurfacePoint closest(const Eigen::Vector3d& query) const;

  // closest() for every row of queries (#Q by 3), on several threads.
  // Output: out resized to #Q. Throws humanfit::Error naming the first non-finite row.
  void closestAll(const Points& queries, std::vector<SurfacePoint>& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace humanfit
