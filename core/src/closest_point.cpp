#include <humanfit/core/closest_point.h>

#include <humanfit/core/error.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <sstream>

#include "aabb_tree.h"
#include "humanfit/core/parallel_for.h"
#include "humanfit/core/mesh_checks.h"

namespace humanfit {
namespace {

// A triangle whose height is below this fraction of its longest edge is treated as its
// three edges: Ericson's region tests divide by the squared area, which is only
// accurate to about (machine epsilon / fraction^2) for such slivers.
constexpr double kSliverFraction = 1e-5;
// Queries per thread below which closestAll() runs on the calling thread.
constexpr int kMinQueriesPerThread = 256;

std::string formatPoint(const Eigen::Vector3d& point) {
  std::ostringstream text;
  text << "(" << point.x() << ", " << point.y() << ", " << point.z() << ")";
  return text.str();
}

// Closest point to p on the segment from corner i (at x) to corner j (at y); writes
// the barycentric weights of the triangle's corners.
Eigen::Vector3d closestPointOnEdge(const Eigen::Vector3d& p, const Eigen::Vector3d& x, const Eigen::Vector3d& y, int i,
                                   int j, Eigen::Vector3d& barycentric) {
  const Eigen::Vector3d direction = y - x;
  const double length_squared = direction.squaredNorm();
  double t = 0.0;
  if (length_squared > 0.0) t = std::clamp((p - x).dot(direction) / length_squared, 0.0, 1.0);
  barycentric.setZero();
  barycentric[i] += 1.0 - t;
  barycentric[j] += t;
  return x + t * direction;
}

// A degenerate triangle is the union of its edges.
Eigen::Vector3d closestPointOnDegenerateTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                 const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                                 Eigen::Vector3d& barycentric) {
  const Eigen::Vector3d* corners[3] = {&a, &b, &c};
  double best_squared_distance = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_point = a;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    Eigen::Vector3d weights;
    const Eigen::Vector3d point = closestPointOnEdge(p, *corners[i], *corners[j], i, j, weights);
    const double squared_distance = (point - p).squaredNorm();
    if (squared_distance < best_squared_distance) {
      best_squared_distance = squared_distance;
      best_point = point;
      barycentric = weights;
    }
  }
  return best_point;
}

}  // namespace

Eigen::Vector3d closestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c, Eigen::Vector3d* barycentric) {
  Eigen::Vector3d weights;
  Eigen::Vector3d point;
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;
  const double longest_squared = std::max({ab.squaredNorm(), ac.squaredNorm(), (c - b).squaredNorm()});
  // |ab x ac| / longest edge is the height over the longest edge.
  const double fraction_squared = kSliverFraction * kSliverFraction;
  if (ab.cross(ac).squaredNorm() <= fraction_squared * longest_squared * longest_squared) {
    point = closestPointOnDegenerateTriangle(p, a, b, c, weights);
    if (barycentric) *barycentric = weights;
    return point;
  }

  // Ericson, Real-Time Collision Detection, 5.1.5: find the Voronoi region of p.
  const Eigen::Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  const double vc = d1 * d4 - d3 * d2;
  const double vb = d5 * d2 - d1 * d6;
  const double va = d3 * d6 - d5 * d4;
  if (d1 <= 0.0 && d2 <= 0.0) {  // vertex a
    weights << 1.0, 0.0, 0.0;
    point = a;
  } else if (d3 >= 0.0 && d4 <= d3) {  // vertex b
    weights << 0.0, 1.0, 0.0;
    point = b;
  } else if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {  // edge ab; d1 - d3 = |ab|^2 > 0
    const double v = d1 / (d1 - d3);
    weights << 1.0 - v, v, 0.0;
    point = a + v * ab;
  } else if (d6 >= 0.0 && d5 <= d6) {  // vertex c
    weights << 0.0, 0.0, 1.0;
    point = c;
  } else if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {  // edge ac; d2 - d6 = |ac|^2 > 0
    const double w = d2 / (d2 - d6);
    weights << 1.0 - w, 0.0, w;
    point = a + w * ac;
  } else if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {  // edge bc
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    weights << 0.0, 1.0 - w, w;
    point = b + w * (c - b);
  } else {  // interior: va, vb, vc > 0 are the (scaled) barycentric coordinates
    const double denominator = 1.0 / (va + vb + vc);
    const double v = vb * denominator;
    const double w = vc * denominator;
    weights << 1.0 - v - w, v, w;
    point = a + v * ab + w * ac;
  }
  if (barycentric) *barycentric = weights;
  return point;
}

struct MeshClosestPoint::Impl {
  int num_vertices = 0;
  internal::AabbTree tree;
  double built_looseness = 1.0;

  void build(const Points& vertices, const Triangles& faces) {
    tree.build(vertices, faces);
    built_looseness = tree.looseness();
  }
};

MeshClosestPoint::MeshClosestPoint(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
  if (mesh.numFaces() == 0 || mesh.numVertices() == 0) {
    throw Error("MeshClosestPoint: the mesh is empty (" + std::to_string(mesh.numVertices()) + " vertices, " +
                std::to_string(mesh.numFaces()) + " faces); closest points need at least one triangle");
  }
  requireFaceIndicesInRange(mesh.faces, mesh.numVertices(), "MeshClosestPoint: ");
  requireFiniteRows(mesh.vertices, "MeshClosestPoint: ");
  impl_->num_vertices = mesh.numVertices();
  impl_->build(mesh.vertices, mesh.faces);
}

MeshClosestPoint::~MeshClosestPoint() = default;
MeshClosestPoint::MeshClosestPoint(MeshClosestPoint&&) noexcept = default;
MeshClosestPoint& MeshClosestPoint::operator=(MeshClosestPoint&&) noexcept = default;

int MeshClosestPoint::numVertices() const { return impl_->num_vertices; }

int MeshClosestPoint::numFaces() const { return static_cast<int>(impl_->tree.faces().rows()); }

void MeshClosestPoint::update(const Points& vertices) {
  if (vertices.rows() != impl_->num_vertices) {
    throw Error("MeshClosestPoint::update: expected " + std::to_string(impl_->num_vertices) +
                " vertex positions (the mesh's vertex count), got " + std::to_string(vertices.rows()));
  }
  requireFiniteRows(vertices, "MeshClosestPoint::update: ");
  impl_->tree.refit(vertices);
  if (impl_->tree.looseness() > 1.5 * impl_->built_looseness) {
    const Triangles faces = impl_->tree.faces();  // build() overwrites the tree's copy
    impl_->build(vertices, faces);
  }
}

SurfacePoint MeshClosestPoint::closest(const Eigen::Vector3d& query) const {
  if (!query.allFinite()) {
    throw Error("MeshClosestPoint: the query point " + formatPoint(query) + " is not finite");
  }
  return impl_->tree.closest(query);
}

void MeshClosestPoint::closestAll(const Points& queries, std::vector<SurfacePoint>& out) const {
  for (Eigen::Index row = 0; row < queries.rows(); ++row) {
    if (!queries.row(row).allFinite()) {
      throw Error("MeshClosestPoint: query " + std::to_string(row) + " " + formatPoint(queries.row(row).transpose()) +
                  " is not finite");
    }
  }
  out.resize(static_cast<size_t>(queries.rows()));
  parallelFor(static_cast<int>(queries.rows()), kMinQueriesPerThread, [&](int begin, int end) {
    for (int q = begin; q < end; ++q) {
      out[q] = impl_->tree.closest(queries.row(q).transpose());
    }
  });
}

}  // namespace humanfit
