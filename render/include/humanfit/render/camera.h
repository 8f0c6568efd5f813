#pragma once
// Orthographic views of a subject: the named directions (front, side, back, top) relative
// to how the subject stands, and the camera that maps world points to pixels.
//
// Camera coordinates: x to the right of the picture, y up the picture, z toward the viewer
// (so a larger z is nearer). Pixel coordinates: x from the left edge, y from the top edge,
// continuous, pixel (i, j) covering [i, i + 1) x [j, j + 1) with its centre at
// (i + 0.5, j + 0.5).

#include <Eigen/Core>
#include <string>
#include <vector>

namespace humanfit {

// The subject's up direction and the direction it faces, in world coordinates. The
// conventions (docs/ARCHITECTURE.md): +Y up, facing +Z.
struct ViewFrame {
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  Eigen::Vector3d forward = Eigen::Vector3d::UnitZ();

  // The frame of a body turned by `rotation` (its root joint's world rotation): up is the
  // rotated +Y, forward the rotated +Z.
  static ViewFrame ofRotation(const Eigen::Matrix3d& rotation);
};

// front: facing the subject (its left on the picture's right); side: from its left (it
// faces the picture's left); back: from behind; top: from above, its front toward the
// picture's bottom.
enum class ViewDirection { Front, Side, Back, Top };

// "front", "side", "back", "top".
std::string viewDirectionName(ViewDirection view);
// Parses one name. Throws humanfit::Error quoting it and listing the names.
ViewDirection parseViewDirection(const std::string& name);
// Parses a comma-separated list ("front,side,back"); spaces around names are ignored.
// Throws humanfit::Error on an empty list or an unknown name.
std::vector<ViewDirection> parseViewDirections(const std::string& list);

// The world-to-camera rotation of a view: its rows are the picture's right, the picture's
// up and the direction toward the viewer, in world coordinates.
// Throws humanfit::Error when frame.up is zero or frame.forward is zero or parallel to it
// (forward is made perpendicular to up first).
Eigen::Matrix3d viewRotation(ViewDirection view, const ViewFrame& frame);

struct OrthographicCamera {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // world to camera
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();        // world point drawn at (pixel_x, pixel_y)
  double pixel_x = 0.0, pixel_y = 0.0;                     // pixel coordinates of `centre`
  double pixels_per_unit = 1.0;                            // pixels per world unit (> 0)

  // (pixel x, pixel y, depth): depth is the camera z of the point relative to `centre`, in
  // world units, larger toward the viewer.
  Eigen::Vector3d project(const Eigen::Vector3d& world) const;
  // The world point at pixel coordinates (x, y) and depth 0, and the unit direction
  // looking into the picture: the ray whose hits are drawn at (x, y).
  void pixelRay(double x, double y, Eigen::Vector3d& origin, Eigen::Vector3d& direction) const;
};

}  // namespace humanfit
