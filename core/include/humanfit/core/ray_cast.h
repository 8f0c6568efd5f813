#pragma once
// Ray casting against triangle meshes: the nearest intersection of a ray with a mesh,
// with the face hit and the barycentric coordinates of the hit point.
//
// rayTriangleIntersection is the Moller-Trumbore test (Moller and Trumbore, Fast,
// Minimum Storage Ray/Triangle Intersection, Journal of Graphics Tools 2(1), 1997).
// MeshRayCaster answers nearest-hit queries for a whole mesh with the same
// bounding-volume hierarchy of axis-aligned boxes as MeshClosestPoint (median split;
// slab test per box, nearer child first, pruned by the nearest hit found so far).

#include <humanfit/core/mesh.h>

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <vector>

namespace humanfit {

// The nearest intersection of a ray with a mesh.
struct RayHit {
  int face = -1;                                              // row of the mesh's faces; -1: no hit
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();      // weights of the face's corners 0, 1, 2
  Eigen::Vector3d point = Eigen::Vector3d::Zero();            // origin + distance * direction
  double distance = std::numeric_limits<double>::infinity();  // along the unit direction, metres

  bool hit() const { return face >= 0; }
};

// Moller-Trumbore: does the ray origin + t direction (t >= 0) cross triangle (a, b, c)?
// Inputs:
//   origin, direction  the ray; direction need not be unit length
//   a, b, c            triangle corners; a degenerate triangle (zero area) is never hit,
//                      nor is a triangle the ray runs parallel to
// Outputs (written only on a hit):
//   t            ray parameter of the hit, >= 0 (the distance when direction is unit)
//   barycentric  (wa, wb, wc), each in [0, 1], summing to 1; hit = wa a + wb b + wc c
// Returns true on a hit. Both sides of the triangle count.
bool rayTriangleIntersection(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, const Eigen::Vector3d& a,
                             const Eigen::Vector3d& b, const Eigen::Vector3d& c, double& t,
                             Eigen::Vector3d& barycentric);

// Nearest-hit ray queries on one triangle mesh. Queries are const and safe to run from
// several threads at once. The object keeps its own copy of the mesh.
class MeshRayCaster {
 public:
  // Inputs:
  //   mesh  vertices #V by 3 (finite), faces #F by 3 with indices in [0, #V), #F >= 1.
  //         Degenerate faces are allowed (and never hit). Normals and colours are ignored.
  // Throws humanfit::Error on an empty mesh, a face index out of range or a non-finite
  // vertex (naming the face / vertex).
  explicit MeshRayCaster(const TriangleMesh& mesh);
  ~MeshRayCaster();
  MeshRayCaster(MeshRayCaster&&) noexcept;
  MeshRayCaster& operator=(MeshRayCaster&&) noexcept;
  MeshRayCaster(const MeshRayCaster&) = delete;
  MeshRayCaster& operator=(const MeshRayCaster&) = delete;

  int numFaces() const;

  // The nearest face (front or back side) hit by origin + t direction, 0 <= t <= max_distance.
  // direction is normalised here, so RayHit::distance is in metres. On ties (a ray through
  // a shared edge) any of the faces involved may be returned. Returns face -1 on a miss.
  // Throws humanfit::Error on a non-finite origin or direction, a zero direction, or a
  // negative or NaN max_distance.
  RayHit firstHit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                  double max_distance = std::numeric_limits<double>::infinity()) const;

  // firstHit() for every row of origins and directions (#R by 3 each), on several threads.
  // Output: hits resized to #R. Throws as firstHit (naming the row) or on different row counts.
  void firstHitAll(const Points& origins, const Points& directions, std::vector<RayHit>& hits,
                   double max_distance = std::numeric_limits<double>::infinity()) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace humanfit
