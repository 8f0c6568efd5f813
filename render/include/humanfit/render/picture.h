#pragma once
// A picture of one or more shapes from several views side by side, as `humanfit render`
// and the previews of `fit` and `register` draw them:
//
//   +--------------------------------------------------------------+
//   | title                                                        |
//   | label 1        | label 2        | ...                        |
//   |   panel 1      |   panel 2      |   (one view each, any      |
//   |                |                |    subset of the shapes)   |
//   | caption [blue ======== colour bar ======== red]              |
//   |          0                 5                 10 mm           |
//   +--------------------------------------------------------------+
//
// Every panel uses the same scale (pixels per world unit), the largest at which every
// panel's shapes fit inside it with a margin, so the panels compare like for like; each
// panel is centred on the bounds of its own shapes.

#include <optional>
#include <string>
#include <vector>

#include "humanfit/core/mesh.h"
#include "humanfit/render/camera.h"
#include "humanfit/render/image.h"
#include "humanfit/render/rasterizer.h"

namespace humanfit {

struct PictureShape {
  // A mesh when it has faces, else a point cloud. Colours per vertex when present, else
  // `colour`; normals used for the lighting when present.
  TriangleMesh geometry;
  Rgb colour = {200, 200, 200};
  Shading shading = Shading::Phong;
  // Point clouds: disc radius in pixels; 0 sizes the discs from the cloud's point spacing:
  // 1.5 times the median nearest-neighbour distance of a sample of the points, at least
  // 0.75 pixels (randomly placed samples leave holes between discs of 0.6 times it, which
  // would merely touch on a regular grid, and still some at 1.0).
  double point_radius = 0.0;
};

struct PictureMarker {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Rgb colour = {0, 200, 0};
};

struct PicturePanel {
  ViewDirection view = ViewDirection::Front;
  std::vector<int> shapes;             // indices into PictureSpec::shapes, drawn in this order
  std::vector<PictureMarker> markers;  // drawn over the shapes, hollow where they hide them
  std::string label;                   // drawn above the panel ("" for none)
};

// A horizontal bar of the blueToRed scale (color_map.h) from 0 to max_value, labelled at
// 0, max_value / 2 and max_value, with `unit` after the last label and `caption` before
// the bar.
struct ColorBar {
  double max_value = 10.0;
  std::string unit = "mm";
  std::string caption;
};

struct PictureSpec {
  int width = 960, height = 440;
  Rgb background = {255, 255, 255};
  std::string title;  // one line, shortened with "..." to the width
  ViewFrame frame;    // the shapes' up and forward directions (the views are relative to it)
  std::vector<PictureShape> shapes;
  std::vector<PicturePanel> panels;  // one row, left to right, of equal widths
  std::optional<ColorBar> color_bar;
  // Markers' half size in pixels and how far (world units) a surface may lie in front of a
  // marker before it is drawn hollow (DepthCanvas::drawMarker): 5 cm, less than the depth of
  // a limb, more than a landmark on a silhouette's edge lies behind the surface its pixel
  // shows (about 2 cm for the top of a head seen from the front at 200 pixels per metre).
  int marker_half_size = 3;
  double marker_depth_tolerance = 0.05;
};

// Where each panel went, for tests and for callers that draw more on the image.
struct PanelPlacement {
  Viewport viewport;          // the panel's drawing area (its label is above it)
  OrthographicCamera camera;  // maps world points to the image's pixels
};

struct Picture {
  Image image;
  std::vector<PanelPlacement> panels;  // in the order of PictureSpec::panels
  Viewport title;                      // the title's band
  std::optional<Viewport> color_bar;   // the gradient's rectangle: its first column is 0, its last max_value
};

// Draws the picture. Throws humanfit::Error when there are no panels, a panel names a shape
// that does not exist or has none, every shape is empty, the frame is degenerate
// (viewRotation), a shape is malformed (DepthCanvas), or the size leaves a panel less than
// 8 pixels wide or high (the message gives the smallest size that works).
Picture renderPicture(const PictureSpec& spec);

}  // namespace humanfit
