#include "humanfit/render/rasterizer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "humanfit/core/error.h"
#include "humanfit/core/mesh_checks.h"
#include "humanfit/core/mesh_normals.h"

namespace humanfit {
namespace {

constexpr float kFar = -std::numeric_limits<float>::infinity();
constexpr double kUnlitPointShade = 0.85;

Rgb shaded(const Eigen::Vector3d& colour, double shade) {
  const auto channel = [&](double value) {
    return static_cast<std::uint8_t>(std::clamp(std::lround(value * shade), 0L, 255L));
  };
  return {channel(colour.x()), channel(colour.y()), channel(colour.z())};
}

double lightShade(const Eigen::Vector3d& normal) {
  const double length = normal.norm();
  if (!(length > 0.0)) return kAmbientLight;
  return kAmbientLight + (1.0 - kAmbientLight) * std::abs(normal.dot(headlightDirection())) / length;
}

Eigen::Vector3d asVector(Rgb colour) { return {double(colour.r), double(colour.g), double(colour.b)}; }

// Throws humanfit::Error when the shape's colours or normals are not one per vertex.
void checkAttributes(const TriangleMesh& shape, const char* what) {
  const Eigen::Index count = shape.vertices.rows();
  if (shape.hasColors() && shape.colors.rows() != count) {
    throw Error(std::string("cannot draw the ") + what + ": it has " + std::to_string(shape.colors.rows()) +
                " colours for " + std::to_string(count) + " vertices");
  }
  if (shape.hasNormals() && shape.normals.rows() != count) {
    throw Error(std::string("cannot draw the ") + what + ": it has " + std::to_string(shape.normals.rows()) +
                " normals for " + std::to_string(count) + " vertices");
  }
}

Eigen::Vector3d vertexColour(const TriangleMesh& shape, Eigen::Index vertex, const Eigen::Vector3d& uniform) {
  if (!shape.hasColors()) return uniform;
  return shape.colors.row(vertex).cast<double>().transpose();
}

}  // namespace

Eigen::Vector3d headlightDirection() { return Eigen::Vector3d(-0.35, 0.45, 1.0).normalized(); }

DepthCanvas::DepthCanvas(Image& image, const Viewport& viewport) : image_(image), viewport_(viewport) {
  if (viewport.width < 1 || viewport.height < 1 || viewport.x < 0 || viewport.y < 0 ||
      viewport.x + viewport.width > image.width() || viewport.y + viewport.height > image.height()) {
    throw Error("viewport " + std::to_string(viewport.width) + "x" + std::to_string(viewport.height) + " at (" +
                std::to_string(viewport.x) + ", " + std::to_string(viewport.y) + ") is empty or outside the " +
                std::to_string(image.width()) + "x" + std::to_string(image.height()) + " image");
  }
  depth_.assign(static_cast<std::size_t>(viewport.width) * viewport.height, kFar);
}

bool DepthCanvas::covered(int x, int y) const { return viewport_.contains(x, y) && depthAt(x, y) > kFar; }

void DepthCanvas::drawMesh(const OrthographicCamera& camera, const TriangleMesh& mesh, Rgb colour, Shading shading) {
  checkAttributes(mesh, "mesh");
  const Eigen::Index num_vertices = mesh.vertices.rows();
  requireFaceIndicesInRange(mesh.faces, num_vertices, "cannot draw the mesh: ");
  Points projected(num_vertices, 3);
  for (Eigen::Index v = 0; v < num_vertices; ++v) {
    projected.row(v) = camera.project(mesh.vertices.row(v).transpose()).transpose();
  }
  // Normals in camera coordinates: per face for Flat, per vertex for Phong.
  const Points world_normals = shading == Shading::Flat
                                   ? faceNormals(mesh.vertices, mesh.faces)
                                   : (mesh.hasNormals() ? mesh.normals : vertexNormals(mesh.vertices, mesh.faces));
  const Points normals = world_normals * camera.rotation.transpose();
  const Eigen::Vector3d uniform = asVector(colour);

  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    const int i0 = mesh.faces(f, 0), i1 = mesh.faces(f, 1), i2 = mesh.faces(f, 2);
    const Eigen::Vector3d p0 = projected.row(i0), p1 = projected.row(i1), p2 = projected.row(i2);
    const double area = (p1.x() - p0.x()) * (p2.y() - p0.y()) - (p1.y() - p0.y()) * (p2.x() - p0.x());
    if (!(std::abs(area) > 0.0)) continue;  // seen edge-on, degenerate, or not finite
    const int x_begin = std::max(viewport_.x, static_cast<int>(std::ceil(std::min({p0.x(), p1.x(), p2.x()}) - 0.5)));
    const int x_end = std::min(viewport_.x + viewport_.width - 1,
                               static_cast<int>(std::floor(std::max({p0.x(), p1.x(), p2.x()}) - 0.5)));
    const int y_begin = std::max(viewport_.y, static_cast<int>(std::ceil(std::min({p0.y(), p1.y(), p2.y()}) - 0.5)));
    const int y_end = std::min(viewport_.y + viewport_.height - 1,
                               static_cast<int>(std::floor(std::max({p0.y(), p1.y(), p2.y()}) - 0.5)));
    if (x_begin > x_end || y_begin > y_end) continue;
    const Eigen::Vector3d c0 = vertexColour(mesh, i0, uniform), c1 = vertexColour(mesh, i1, uniform),
                          c2 = vertexColour(mesh, i2, uniform);
    const bool flat = shading == Shading::Flat;
    const Eigen::Vector3d n0 = normals.row(flat ? f : i0), n1 = normals.row(flat ? f : i1),
                          n2 = normals.row(flat ? f : i2);
    const double flat_shade = flat ? lightShade(n0) : 0.0;
    for (int y = y_begin; y <= y_end; ++y) {
      const double cy = y + 0.5;
      for (int x = x_begin; x <= x_end; ++x) {
        const double cx = x + 0.5;
        // Barycentric weights of the pixel centre: signed sub-areas over the whole area.
        const double w0 = ((p1.x() - cx) * (p2.y() - cy) - (p1.y() - cy) * (p2.x() - cx)) / area;
        const double w1 = ((p2.x() - cx) * (p0.y() - cy) - (p2.y() - cy) * (p0.x() - cx)) / area;
        const double w2 = 1.0 - w0 - w1;
        if (w0 < 0.0 || w1 < 0.0 || w2 < 0.0) continue;
        const float depth = static_cast<float>(w0 * p0.z() + w1 * p1.z() + w2 * p2.z());
        float& stored = depthAt(x, y);
        if (depth <= stored) continue;
        stored = depth;
        const double shade = flat ? flat_shade : lightShade(w0 * n0 + w1 * n1 + w2 * n2);
        image_.set(x, y, shaded(w0 * c0 + w1 * c1 + w2 * c2, shade));
      }
    }
  }
}

void DepthCanvas::drawPoints(const OrthographicCamera& camera, const TriangleMesh& cloud, Rgb colour, double radius) {
  if (!(radius >= 0.0)) throw Error("cannot draw points with a radius of " + std::to_string(radius) + " pixels");
  checkAttributes(cloud, "points");
  const Eigen::Vector3d uniform = asVector(colour);
  const bool lit = cloud.hasNormals();
  const int reach = static_cast<int>(std::ceil(radius));
  const double squared_radius = radius * radius;
  for (Eigen::Index i = 0; i < cloud.vertices.rows(); ++i) {
    const Eigen::Vector3d p = camera.project(cloud.vertices.row(i).transpose());
    if (!p.allFinite()) continue;
    const int home_x = static_cast<int>(std::floor(p.x())), home_y = static_cast<int>(std::floor(p.y()));
    if (home_x + reach < viewport_.x || home_x - reach >= viewport_.x + viewport_.width ||
        home_y + reach < viewport_.y || home_y - reach >= viewport_.y + viewport_.height) {
      continue;
    }
    const double shade = lit ? lightShade(camera.rotation * cloud.normals.row(i).transpose()) : kUnlitPointShade;
    const Rgb pixel = shaded(vertexColour(cloud, i, uniform), shade);
    const float depth = static_cast<float>(p.z());
    for (int y = home_y - reach; y <= home_y + reach; ++y) {
      for (int x = home_x - reach; x <= home_x + reach; ++x) {
        if (!viewport_.contains(x, y)) continue;
        const double dx = x + 0.5 - p.x(), dy = y + 0.5 - p.y();
        if (dx * dx + dy * dy > squared_radius && !(x == home_x && y == home_y)) continue;
        float& stored = depthAt(x, y);
        if (depth <= stored) continue;
        stored = depth;
        image_.set(x, y, pixel);
      }
    }
  }
}

void DepthCanvas::drawMarker(const OrthographicCamera& camera, const Eigen::Vector3d& position, Rgb colour,
                             int half_size, double depth_tolerance) {
  const Eigen::Vector3d p = camera.project(position);
  if (!p.allFinite()) return;
  const int cx = static_cast<int>(std::floor(p.x())), cy = static_cast<int>(std::floor(p.y()));
  if (!viewport_.contains(cx, cy)) return;
  const bool hidden = depthAt(cx, cy) > p.z() + depth_tolerance;
  const int outer = half_size + 1;
  for (int y = cy - outer; y <= cy + outer; ++y) {
    for (int x = cx - outer; x <= cx + outer; ++x) {
      if (!viewport_.contains(x, y)) continue;
      const int ring = std::max(std::abs(x - cx), std::abs(y - cy));
      if (ring == outer) {
        image_.set(x, y, {0, 0, 0});
      } else if (!hidden || ring == half_size) {
        image_.set(x, y, colour);
      }
    }
  }
}

}  // namespace humanfit
