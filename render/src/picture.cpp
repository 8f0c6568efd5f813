#include "humanfit/render/picture.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "humanfit/core/error.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/render/color_map.h"
#include "humanfit/render/text.h"

namespace humanfit {
namespace {

constexpr int kEdge = 4;          // pixels between the picture's edge and its text
constexpr int kPanelPadding = 2;  // pixels around each panel's drawing area
constexpr int kShapeMargin = 6;   // pixels between the shapes' bounds and the drawing area's edge
constexpr int kMinPanelSide = 8;
constexpr int kBarHeight = 12;
constexpr int kBarBand = kBarHeight + 2 + kTextCellHeight + 8;
constexpr int kLabelBand = kTextCellHeight + 2;
constexpr int kSpacingSample = 1000;
const Rgb kTitleColour = {0, 0, 0};
const Rgb kLabelColour = {70, 70, 70};

// The bands of the picture, top to bottom, and the panels' drawing areas.
struct Layout {
  int title_scale = 1;
  int title_height = 0;
  int label_height = 0;
  int bar_height = 0;
  std::vector<Viewport> panels;
};

Layout layoutOf(const PictureSpec& spec) {
  Layout layout;
  if (!spec.title.empty()) {
    layout.title_scale = (spec.height >= 200 && textWidth(spec.title, 2) <= spec.width - 2 * kEdge) ? 2 : 1;
    layout.title_height = kTextCellHeight * layout.title_scale + 6;
  }
  for (const PicturePanel& panel : spec.panels) {
    if (!panel.label.empty()) layout.label_height = kLabelBand;
  }
  if (spec.color_bar) layout.bar_height = kBarBand;
  const int count = static_cast<int>(spec.panels.size());
  const int panel_width = spec.width / count;
  const int row_height = spec.height - layout.title_height - layout.bar_height;
  const Viewport first = {kPanelPadding, layout.title_height + layout.label_height, panel_width - 2 * kPanelPadding,
                          row_height - layout.label_height - kPanelPadding};
  if (first.width < kMinPanelSide || first.height < kMinPanelSide) {
    const int min_width = count * (kMinPanelSide + 2 * kPanelPadding);
    const int min_height =
        layout.title_height + layout.bar_height + layout.label_height + kMinPanelSide + kPanelPadding;
    throw Error("a picture of " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                " pixels is too small for " + std::to_string(count) + " panels" +
                (spec.title.empty() ? "" : " with a title") + (spec.color_bar ? " and a colour bar" : "") +
                ": make it at least " + std::to_string(min_width) + "x" + std::to_string(min_height));
  }
  for (int i = 0; i < count; ++i) {
    Viewport viewport = first;
    viewport.x = i * panel_width + kPanelPadding;
    layout.panels.push_back(viewport);
  }
  return layout;
}

// The median distance from a sample of the points to their nearest other point.
double pointSpacing(const Points& points) {
  if (points.rows() < 2) return 0.0;
  const KdTree tree(points);
  const Points sample = evenlyStridedRows(points, kSpacingSample);
  std::vector<double> spacings;
  std::vector<int> indices;
  std::vector<double> squared;
  for (Eigen::Index i = 0; i < sample.rows(); ++i) {
    tree.kNearest(sample.row(i).transpose(), 2, indices, squared);
    if (squared.size() == 2) spacings.push_back(std::sqrt(squared[1]));
  }
  if (spacings.empty()) return 0.0;
  std::nth_element(spacings.begin(), spacings.begin() + spacings.size() / 2, spacings.end());
  return spacings[spacings.size() / 2];
}

struct Bounds {
  Eigen::Vector2d min = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d max = -Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  void add(const Eigen::Vector2d& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  bool empty() const { return !(min.x() <= max.x()); }
};

// The bounds of a panel's shapes in its view (camera x and y, world units).
Bounds panelBounds(const PictureSpec& spec, const PicturePanel& panel, const Eigen::Matrix3d& rotation) {
  Bounds bounds;
  const Eigen::Matrix<double, 2, 3> plane = rotation.topRows<2>();
  for (int index : panel.shapes) {
    const Points& vertices = spec.shapes[static_cast<std::size_t>(index)].geometry.vertices;
    for (Eigen::Index v = 0; v < vertices.rows(); ++v) {
      const Eigen::Vector2d p = plane * vertices.row(v).transpose();
      if (p.allFinite()) bounds.add(p);
    }
  }
  return bounds;
}

void checkPanels(const PictureSpec& spec) {
  if (spec.panels.empty()) throw Error("a picture needs at least one panel (view)");
  for (std::size_t p = 0; p < spec.panels.size(); ++p) {
    if (spec.panels[p].shapes.empty()) throw Error("picture panel " + std::to_string(p) + " shows no shape");
    for (int index : spec.panels[p].shapes) {
      if (index < 0 || index >= static_cast<int>(spec.shapes.size())) {
        throw Error("picture panel " + std::to_string(p) + " names shape " + std::to_string(index) + " of " +
                    std::to_string(spec.shapes.size()));
      }
    }
  }
}

std::string numberLabel(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

Viewport drawColorBar(Image& image, const ColorBar& bar, int top) {
  const int caption_width = bar.caption.empty() ? 0 : textWidth(bar.caption) + 8;
  const int x = kEdge + caption_width;
  const int width = std::min(360, image.width() - x - kEdge);
  if (width < 2) throw Error("the picture is too narrow for its colour bar and caption '" + bar.caption + "'");
  if (!bar.caption.empty()) drawText(image, kEdge, top + 1, bar.caption, kLabelColour);
  for (int column = 0; column < width; ++column) {
    image.fillRectangle(x + column, top, 1, kBarHeight, blueToRed(static_cast<double>(column) / (width - 1)));
  }
  const int label_y = top + kBarHeight + 2;
  const std::string middle = numberLabel(bar.max_value / 2), last = numberLabel(bar.max_value) + " " + bar.unit;
  drawText(image, x, label_y, "0", kLabelColour);
  drawText(image, x + width / 2 - textWidth(middle) / 2, label_y, middle, kLabelColour);
  drawText(image, x + width - textWidth(last), label_y, last, kLabelColour);
  return {x, top, width, kBarHeight};
}

}  // namespace

Picture renderPicture(const PictureSpec& spec) {
  checkPanels(spec);
  Picture picture;
  picture.image = Image(spec.width, spec.height, spec.background);
  const Layout layout = layoutOf(spec);

  std::vector<Eigen::Matrix3d> rotations;
  std::vector<Bounds> bounds;
  double pixels_per_unit = std::numeric_limits<double>::infinity();
  for (std::size_t p = 0; p < spec.panels.size(); ++p) {
    rotations.push_back(viewRotation(spec.panels[p].view, spec.frame));
    bounds.push_back(panelBounds(spec, spec.panels[p], rotations.back()));
    if (bounds.back().empty()) continue;
    const Eigen::Vector2d extent = (bounds.back().max - bounds.back().min).cwiseMax(1e-12);
    const Viewport& viewport = layout.panels[p];
    pixels_per_unit = std::min({pixels_per_unit, (viewport.width - 2 * kShapeMargin) / extent.x(),
                                (viewport.height - 2 * kShapeMargin) / extent.y()});
  }
  if (!std::isfinite(pixels_per_unit)) throw Error("nothing to draw: every shape of the picture is empty");

  std::vector<double> point_radii(spec.shapes.size(), 0.0);
  for (std::size_t s = 0; s < spec.shapes.size(); ++s) {
    const PictureShape& shape = spec.shapes[s];
    if (shape.geometry.numFaces() > 0) continue;
    const double touching = 1.5 * pointSpacing(shape.geometry.vertices) * pixels_per_unit;
    point_radii[s] = shape.point_radius > 0.0 ? shape.point_radius : std::max(0.75, touching);
  }

  for (std::size_t p = 0; p < spec.panels.size(); ++p) {
    const PicturePanel& panel = spec.panels[p];
    const Viewport& viewport = layout.panels[p];
    OrthographicCamera camera;
    camera.rotation = rotations[p];
    const Eigen::Vector2d middle =
        bounds[p].empty() ? Eigen::Vector2d::Zero() : Eigen::Vector2d(0.5 * (bounds[p].min + bounds[p].max));
    camera.centre = rotations[p].transpose() * Eigen::Vector3d(middle.x(), middle.y(), 0.0);
    camera.pixel_x = viewport.x + 0.5 * viewport.width;
    camera.pixel_y = viewport.y + 0.5 * viewport.height;
    camera.pixels_per_unit = pixels_per_unit;
    DepthCanvas canvas(picture.image, viewport);
    for (int index : panel.shapes) {
      const PictureShape& shape = spec.shapes[static_cast<std::size_t>(index)];
      if (shape.geometry.numFaces() > 0) {
        canvas.drawMesh(camera, shape.geometry, shape.colour, shape.shading);
      } else {
        canvas.drawPoints(camera, shape.geometry, shape.colour, point_radii[static_cast<std::size_t>(index)]);
      }
    }
    for (const PictureMarker& marker : panel.markers) {
      canvas.drawMarker(camera, marker.position, marker.colour, spec.marker_half_size, spec.marker_depth_tolerance);
    }
    if (!panel.label.empty()) {
      const std::string label = textFittingWidth(panel.label, viewport.width);
      drawText(picture.image, viewport.x + (viewport.width - textWidth(label)) / 2, layout.title_height + 1, label,
               kLabelColour);
    }
    picture.panels.push_back({viewport, camera});
  }

  picture.title = {0, 0, spec.width, layout.title_height};
  if (!spec.title.empty()) {
    const std::string title = textFittingWidth(spec.title, spec.width - 2 * kEdge, layout.title_scale);
    drawText(picture.image, kEdge, 3, title, kTitleColour, layout.title_scale);
  }
  if (spec.color_bar) picture.color_bar = drawColorBar(picture.image, *spec.color_bar, spec.height - kBarBand + 4);
  return picture;
}

}  // namespace humanfit
