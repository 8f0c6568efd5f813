#pragma once
// Private helper of humanfit_core (not installed): a bounding-volume hierarchy of
// axis-aligned boxes over the triangles of a mesh, for closest-point and ray queries.
//
// The nodes live in one flat array in depth-first order; an internal node's two
// children are adjacent (first, first + 1) and always come after their parent, so a
// refit can walk the array backwards. Leaves hold a range of faces in leaf order, and
// each face's corner positions are stored contiguously in that order.

#include <humanfit/core/closest_point.h>
#include <humanfit/core/mesh.h>
#include <humanfit/core/ray_cast.h>

#include <Eigen/Core>
#include <vector>

namespace humanfit {
namespace internal {

class AabbTree {
 public:
  // Builds the hierarchy by median split of the face centres along the longest axis
  // of their bounds. Inputs are trusted (checked by MeshClosestPoint):
  //   vertices  #V by 3, finite
  //   faces     #F by 3, #F >= 1, indices in [0, #V)
  void build(const Points& vertices, const Triangles& faces);

  // The faces given to build().
  const Triangles& faces() const { return faces_; }

  // Recomputes every box for new vertex positions, keeping the tree's structure.
  void refit(const Points& vertices);

  // Summed surface area of all node boxes divided by the root box's: a measure of how
  // loose the boxes are (it grows when a refit follows a large deformation).
  double looseness() const;

  // The closest point of all faces to query (face = row of the faces given to build()).
  SurfacePoint closest(const Eigen::Vector3d& query) const;

  // The nearest intersection of the ray origin + t direction, 0 <= t <= max_distance,
  // with any face (Moller-Trumbore per face, front and back faces alike). direction is
  // unit length (trusted). Returns a RayHit with face -1 when nothing is hit.
  RayHit firstHit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_distance) const;

 private:
  struct Node {
    Eigen::Vector3d lower;
    Eigen::Vector3d upper;
    int first = 0;  // leaf: first face in leaf order; internal: index of the left child
    int count = 0;  // leaf: number of faces (> 0); internal: 0
  };
  struct Corners {
    Eigen::Vector3d a, b, c;
  };

  void buildNode(int node, int begin, int end, const std::vector<Eigen::Vector3d>& lower,
                 const std::vector<Eigen::Vector3d>& upper, const std::vector<Eigen::Vector3d>& centre);
  void gatherCorners(const Points& vertices);
  void fitLeaf(Node& node) const;

  Triangles faces_;
  std::vector<Node> nodes_;
  std::vector<int> face_order_;   // leaf order -> face row
  std::vector<Corners> corners_;  // leaf order
};

}  // namespace internal
}  // namespace humanfit
