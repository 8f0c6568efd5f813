#include <humanfit/core/ray_cast.h>

#include <humanfit/core/error.h>
#include <humanfit/core/parallel_for.h>
#include "humanfit/core/mesh_checks.h"

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>

#include "aabb_tree.h"

namespace humanfit {
namespace {

// Rays per thread below which firstHitAll() runs on the calling thread.
constexpr int kMinRaysPerThread = 1024;

std::string formatVector(const Eigen::Vector3d& vector) {
  std::ostringstream text;
  text << "(" << vector.x() << ", " << vector.y() << ", " << vector.z() << ")";
  return text.str();
}

}  // namespace

bool rayTriangleIntersection(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, const Eigen::Vector3d& a,
                             const Eigen::Vector3d& b, const Eigen::Vector3d& c, double& t,
                             Eigen::Vector3d& barycentric) {
  // Solve origin + t direction = a + u (b - a) + v (c - a) by Cramer's rule.
  const Eigen::Vector3d edge1 = b - a;
  const Eigen::Vector3d edge2 = c - a;
  const Eigen::Vector3d p = direction.cross(edge2);
  const double determinant = edge1.dot(p);
  // Relative to the sizes involved, so the test does not depend on units.
  const double scale = edge1.norm() * edge2.norm() * direction.norm();
  if (!(std::abs(determinant) > 1e-12 * scale)) return false;  // parallel or degenerate
  const double inverse_determinant = 1.0 / determinant;
  const Eigen::Vector3d to_origin = origin - a;
  const double u = to_origin.dot(p) * inverse_determinant;
  if (u < 0.0 || u > 1.0) return false;
  const Eigen::Vector3d q = to_origin.cross(edge1);
  const double v = direction.dot(q) * inverse_determinant;
  if (v < 0.0 || u + v > 1.0) return false;
  const double hit_t = edge2.dot(q) * inverse_determinant;
  if (hit_t < 0.0) return false;
  t = hit_t;
  barycentric << 1.0 - u - v, u, v;
  return true;
}

struct MeshRayCaster::Impl {
  internal::AabbTree tree;
};

MeshRayCaster::MeshRayCaster(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
  if (mesh.numFaces() == 0 || mesh.numVertices() == 0) {
    throw Error("MeshRayCaster: the mesh is empty (" + std::to_string(mesh.numVertices()) + " vertices, " +
                std::to_string(mesh.numFaces()) + " faces); ray casting needs at least one triangle");
  }
  requireFaceIndicesInRange(mesh.faces, mesh.numVertices(), "MeshRayCaster: ");
  requireFiniteRows(mesh.vertices, "MeshRayCaster: ");
  impl_->tree.build(mesh.vertices, mesh.faces);
}

MeshRayCaster::~MeshRayCaster() = default;
MeshRayCaster::MeshRayCaster(MeshRayCaster&&) noexcept = default;
MeshRayCaster& MeshRayCaster::operator=(MeshRayCaster&&) noexcept = default;

int MeshRayCaster::numFaces() const { return static_cast<int>(impl_->tree.faces().rows()); }

RayHit MeshRayCaster::firstHit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                               double max_distance) const {
  if (!origin.allFinite()) {
    throw Error("MeshRayCaster: the ray origin " + formatVector(origin) + " is not finite");
  }
  const double length = direction.norm();
  if (!direction.allFinite() || !(length > 0.0)) {
    throw Error("MeshRayCaster: the ray direction " + formatVector(direction) + " must be finite and non-zero");
  }
  if (!(max_distance >= 0.0)) {
    throw Error("MeshRayCaster: max_distance must be >= 0, got " + std::to_string(max_distance));
  }
  return impl_->tree.firstHit(origin, direction / length, max_distance);
}

void MeshRayCaster::firstHitAll(const Points& origins, const Points& directions, std::vector<RayHit>& hits,
                                double max_distance) const {
  if (origins.rows() != directions.rows()) {
    throw Error("MeshRayCaster::firstHitAll: " + std::to_string(origins.rows()) + " origins but " +
                std::to_string(directions.rows()) + " directions; expected one of each per ray");
  }
  hits.assign(origins.rows(), RayHit());
  parallelFor(static_cast<int>(origins.rows()), kMinRaysPerThread, [&](int begin, int end) {
    for (int r = begin; r < end; ++r) {
      try {
        hits[r] = firstHit(origins.row(r).transpose(), directions.row(r).transpose(), max_distance);
      } catch (const Error& error) {
        throw Error("ray " + std::to_string(r) + ": " + error.what());
      }
    }
  });
}

}  // namespace humanfit
