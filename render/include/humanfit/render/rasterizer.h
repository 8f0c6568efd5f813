#pragma once
// Software rasterisation of triangle meshes, point clouds and markers into a rectangle of
// an image, with a depth buffer (z-buffer) so nearer surfaces hide farther ones.
//
// A pixel is covered by a triangle when its centre lies inside or on the triangle's
// projection (either winding: both sides are drawn). Depth and the per-vertex attributes
// (colour, normal) are interpolated with the barycentric coordinates of the pixel centre,
// which is exact under an orthographic camera.
//
// Lighting is one directional light at the viewer's shoulder, two-sided (a surface is lit
// the same from either side, so scans whose normals point inward look the same):
//   colour * (ambient + (1 - ambient) * |n . light|)
// There is no specular term, so a surface of a pure colour (red) keeps its hue, only
// darker where it turns away.

#include <vector>

#include "humanfit/core/mesh.h"
#include "humanfit/render/camera.h"
#include "humanfit/render/image.h"

namespace humanfit {

// Normals for the lighting: one per face (Flat), or the vertices' normals interpolated
// across each face (Phong shading: the mesh's own normals, else area-weighted ones).
enum class Shading { Flat, Phong };

// The light's unit direction (toward the light) in camera coordinates, and the ambient share.
Eigen::Vector3d headlightDirection();
constexpr double kAmbientLight = 0.3;

// A rectangle of pixels [x, x + width) x [y, y + height).
struct Viewport {
  int x = 0, y = 0, width = 0, height = 0;
  bool contains(int px, int py) const { return px >= x && py >= y && px < x + width && py < y + height; }
};

// Draws into `image` inside `viewport` only, keeping one depth value per pixel of the
// viewport (initially infinitely far). The image must outlive the canvas.
class DepthCanvas {
 public:
  // Throws humanfit::Error when the viewport is empty or not inside the image.
  DepthCanvas(Image& image, const Viewport& viewport);

  // A triangle mesh. Colour: mesh.colors per vertex when present, else `colour`.
  // Throws humanfit::Error on a face index out of range.
  void drawMesh(const OrthographicCamera& camera, const TriangleMesh& mesh, Rgb colour, Shading shading);

  // Points as discs of `radius` pixels (the pixel holding the point is always drawn), each
  // at its point's depth. Colour: cloud.colors when present, else `colour`; lit by
  // cloud.normals when present, else drawn at a fixed 0.85 of their colour.
  // cloud.faces is ignored. Throws humanfit::Error when radius < 0.
  void drawPoints(const OrthographicCamera& camera, const TriangleMesh& cloud, Rgb colour, double radius);

  // A square marker of side 2 * half_size + 1 pixels with a one-pixel black outline around
  // the projection of `position`: filled with `colour`, or only its edge in `colour` (hollow)
  // when a surface drawn so far lies more than depth_tolerance (world units) in front of it.
  // Markers do not write depth.
  void drawMarker(const OrthographicCamera& camera, const Eigen::Vector3d& position, Rgb colour, int half_size,
                  double depth_tolerance);

  // True when something has been drawn at pixel (x, y) of the image (inside the viewport).
  bool covered(int x, int y) const;

 private:
  std::size_t depthIndex(int x, int y) const {
    return static_cast<std::size_t>(y - viewport_.y) * viewport_.width + (x - viewport_.x);
  }
  float& depthAt(int x, int y) { return depth_[depthIndex(x, y)]; }
  float depthAt(int x, int y) const { return depth_[depthIndex(x, y)]; }

  Image& image_;
  Viewport viewport_;
  std::vector<float> depth_;
};

}  // namespace humanfit
