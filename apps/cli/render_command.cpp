// humanfit render: a PNG picture of a mesh or point cloud from one or more views
// (render/picture.h), in its own colours, or coloured by its distance to another shape
// with the colour bar in millimetres. Coordinates are taken as metres, +Y up, facing +Z.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <regex>

#include "commands.h"
#include "humanfit/core/error.h"
#include "humanfit/core/mesh_normals.h"
#include "humanfit/core/shape_distance.h"
#include "humanfit/registration/registration.h"
#include "humanfit/render/color_map.h"
#include "humanfit/render/picture.h"
#include "humanfit/render/png_io.h"
#include "scan_file.h"

namespace humanfit::cli {
namespace {

struct RenderArguments {
  std::string input;
  std::string output;
  std::string views = "front,side,back";
  std::string color_by;
  std::string to;
  double red_mm = 10.0;
  std::string size;
  std::string title;
};

// "WxH" with positive decimal sides, e.g. "960x440".
std::pair<int, int> parseSize(const std::string& text) {
  std::smatch match;
  if (!std::regex_match(text, match, std::regex("([0-9]{1,5})x([0-9]{1,5})"))) {
    throw Error("--size '" + text + "': give WIDTHxHEIGHT in pixels, e.g. 960x440");
  }
  return {std::stoi(match[1]), std::stoi(match[2])};
}

TriangleMesh readShape(const std::string& path) {
  TriangleMesh shape;
  PointCloud cloud = readScanFile(path, shape.faces);
  shape.vertices = std::move(cloud.points);
  shape.normals = std::move(cloud.normals);
  shape.colors = std::move(cloud.colors);
  return shape;
}

std::string millimetres(double metres) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f mm", 1000.0 * metres);
  return text;
}

void renderShape(const RenderArguments& arguments) {
  if (arguments.color_by == "distance" && arguments.to.empty()) {
    throw Error("render: --color-by distance needs --to OTHER, the mesh or cloud to measure the distance to");
  }
  if (!arguments.color_by.empty() && arguments.color_by != "distance") {
    throw Error("render: --color-by '" + arguments.color_by + "' is not known; the one colouring is 'distance'");
  }
  if (!arguments.to.empty() && arguments.color_by.empty()) {
    throw Error("render: --to is used with --color-by distance; add it or leave --to out");
  }
  const auto start = std::chrono::steady_clock::now();
  const std::vector<ViewDirection> views = parseViewDirections(arguments.views);
  PictureSpec spec;
  if (arguments.size.empty()) {
    spec.width = 240 * static_cast<int>(views.size());
    spec.height = 480;
  } else {
    std::tie(spec.width, spec.height) = parseSize(arguments.size);
  }
  PictureShape shape;
  shape.geometry = readShape(arguments.input);
  const std::string name = std::filesystem::path(arguments.input).filename().string();
  spec.title = name;
  if (arguments.color_by == "distance") {
    const TriangleMesh other = readShape(arguments.to);
    // Along INPUT's normals where OTHER is a cloud without its own (shape_distance.h).
    const Points normals = shape.geometry.numFaces() > 0 ? vertexNormals(shape.geometry.vertices, shape.geometry.faces)
                                                         : shape.geometry.normals;
    const Eigen::VectorXd distances = distancesToShape(shape.geometry.vertices, other, {}, normals);
    shape.geometry.colors = distanceColors(distances, arguments.red_mm / 1000.0);
    const DistanceStatistics statistics = distanceStatistics(distances);
    const std::string other_name = std::filesystem::path(arguments.to).filename().string();
    spec.title = name + ": distance to " + other_name + " mean " + millimetres(statistics.mean) + ", p95 " +
                 millimetres(statistics.p95);
    spec.color_bar = ColorBar{arguments.red_mm, "mm", "distance to " + other_name};
  }
  if (!arguments.title.empty()) spec.title = arguments.title;
  spec.shapes = {shape};
  for (ViewDirection view : views) spec.panels.push_back({view, {0}, {}, viewDirectionName(view)});
  const Picture picture = renderPicture(spec);
  const std::size_t bytes = writePng(picture.image, arguments.output);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("wrote %s (%dx%d pixels, %zu bytes) in %.2f s\n", arguments.output.c_str(), spec.width, spec.height,
              bytes, seconds);
}

}  // namespace

void addRenderCommand(CLI::App& app) {
  auto arguments = std::make_shared<RenderArguments>();
  CLI::App* render = app.add_subcommand(
      "render",
      "Draw a mesh or point cloud to a PNG picture from one or more views side by side (orthographic, shaded, "
      "one scale for every view), in the file's own vertex colours or grey, or coloured by the distance to another "
      "mesh or cloud (blue 0 -> red at --red-mm and beyond, with the colour bar). Coordinates are taken as metres, "
      "+Y up, the subject facing +Z");
  render->add_option("INPUT", arguments->input, std::string("Mesh or point cloud: ") + kReadFormats)
      ->required()
      ->check(CLI::ExistingFile);
  render->add_option("-o,--output", arguments->output, "Picture to write (.png)")->required();
  render->add_option("--views", arguments->views, "Views, comma-separated, left to right: front, side, back, top")
      ->capture_default_str();
  render->add_option("--color-by", arguments->color_by,
                     "'distance': colour INPUT's vertices by their distance to --to (to its surface for a mesh; for a "
                     "cloud, within 2 cm of its nearest point the distance along the cloud's normals, else along "
                     "INPUT's, else to the nearest point)");
  render->add_option("--to", arguments->to, "The mesh or cloud of --color-by distance")->check(CLI::ExistingFile);
  render->add_option("--red-mm", arguments->red_mm, "--color-by distance: the distance drawn fully red, millimetres")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  render->add_option("--size", arguments->size, "Picture size WIDTHxHEIGHT in pixels (default: 240 per view x 480)");
  render->add_option("--title", arguments->title,
                     "Title line (default: the file name, and the distances when coloured)");
  render->callback([arguments] { renderShape(*arguments); });
}

}  // namespace humanfit::cli
