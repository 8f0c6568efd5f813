#include "humanfit/render/camera.h"

#include <Eigen/Geometry>
#include <sstream>

#include "humanfit/core/error.h"

namespace humanfit {

ViewFrame ViewFrame::ofRotation(const Eigen::Matrix3d& rotation) {
  ViewFrame frame;
  frame.up = rotation.col(1);
  frame.forward = rotation.col(2);
  return frame;
}

std::string viewDirectionName(ViewDirection view) {
  switch (view) {
    case ViewDirection::Front:
      return "front";
    case ViewDirection::Side:
      return "side";
    case ViewDirection::Back:
      return "back";
    case ViewDirection::Top:
      return "top";
  }
  throw Error("unknown view direction " + std::to_string(static_cast<int>(view)));
}

ViewDirection parseViewDirection(const std::string& name) {
  for (ViewDirection view : {ViewDirection::Front, ViewDirection::Side, ViewDirection::Back, ViewDirection::Top}) {
    if (name == viewDirectionName(view)) return view;
  }
  throw Error("unknown view '" + name + "': use front, side, back or top");
}

std::vector<ViewDirection> parseViewDirections(const std::string& list) {
  std::vector<ViewDirection> views;
  std::istringstream stream(list);
  for (std::string name; std::getline(stream, name, ',');) {
    const std::size_t begin = name.find_first_not_of(" \t");
    const std::size_t end = name.find_last_not_of(" \t");
    views.push_back(parseViewDirection(begin == std::string::npos ? "" : name.substr(begin, end - begin + 1)));
  }
  if (views.empty()) throw Error("no views given: list some of front, side, back, top, separated by commas");
  return views;
}

Eigen::Matrix3d viewRotation(ViewDirection view, const ViewFrame& frame) {
  if (!(frame.up.norm() > 0.0)) throw Error("view frame: the up direction is zero");
  const Eigen::Vector3d up = frame.up.normalized();
  const Eigen::Vector3d level_forward = frame.forward - frame.forward.dot(up) * up;
  if (!(level_forward.norm() > 1e-9 * frame.forward.norm()) || !(frame.forward.norm() > 0.0)) {
    throw Error("view frame: the forward direction is zero or parallel to the up direction");
  }
  const Eigen::Vector3d forward = level_forward.normalized();
  const Eigen::Vector3d left = up.cross(forward);            // the subject's left
  Eigen::Vector3d toward_viewer = forward, picture_up = up;  // the front view's
  switch (view) {
    case ViewDirection::Front:
      break;
    case ViewDirection::Side:
      toward_viewer = left;
      break;
    case ViewDirection::Back:
      toward_viewer = -forward;
      break;
    case ViewDirection::Top:
      toward_viewer = up;
      picture_up = -forward;
      break;
  }
  Eigen::Matrix3d rotation;
  rotation.row(0) = picture_up.cross(toward_viewer).transpose();
  rotation.row(1) = picture_up.transpose();
  rotation.row(2) = toward_viewer.transpose();
  return rotation;
}

Eigen::Vector3d OrthographicCamera::project(const Eigen::Vector3d& world) const {
  const Eigen::Vector3d local = rotation * (world - centre);
  return {pixel_x + pixels_per_unit * local.x(), pixel_y - pixels_per_unit * local.y(), local.z()};
}

void OrthographicCamera::pixelRay(double x, double y, Eigen::Vector3d& origin, Eigen::Vector3d& direction) const {
  const Eigen::Vector3d local((x - pixel_x) / pixels_per_unit, (pixel_y - y) / pixels_per_unit, 0.0);
  origin = centre + rotation.transpose() * local;
  direction = -rotation.row(2).transpose();
}

}  // namespace humanfit
