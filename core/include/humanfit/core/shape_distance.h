#pragma once
// Distances from points to a shape that is either a triangle mesh or a point cloud: how far
// each vertex of one surface lies from another (a fit from its scan, a scan from a fit).
//
// To a mesh (faces given) the distance is exact: to the closest point of its surface
// (closest_point.h). To a point cloud (no faces) it is the distance to the nearest point,
// except that where that nearest point lies within plane_radius it is the distance along a
// normal: the cloud point's own normal (the distance to its tangent plane) when the cloud
// has normals, else the query point's normal when those are given. So the spacing of the
// cloud's points does not count as distance: a surface through a cloud of a body 2.5 cm
// apart (3,000 points) would otherwise lie about 1 cm from it everywhere.

#include <humanfit/core/mesh.h>

#include <Eigen/Core>

namespace humanfit {

struct ShapeDistanceOptions {
  // Clouds with normals: the tangent plane is used within this distance of the nearest
  // point (the shape's units; 2 cm suits a body in metres). 0 disables the planes.
  double plane_radius = 0.02;
};

// Inputs:
//   points         #P by 3 finite positions
//   shape          vertices #V by 3 (finite, #V >= 1); faces #F by 3 (a mesh) or empty (a
//                  cloud); normals #V by 3 unit vectors or empty (used for clouds only)
//   point_normals  #P by 3 unit normals of the points, or empty (used for clouds without
//                  normals only)
// Output: #P distances, in the units of the coordinates.
// Throws humanfit::Error on an empty shape, point normals of another count than the points,
// a face index out of range, a non-finite vertex or point (naming it).
Eigen::VectorXd distancesToShape(const Points& points, const TriangleMesh& shape,
                                 const ShapeDistanceOptions& options = {}, const Points& point_normals = Points());

}  // namespace humanfit
