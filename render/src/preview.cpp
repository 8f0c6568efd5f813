#include "humanfit/render/preview.h"

#include <chrono>
#include <cstdio>

#include "humanfit/core/error.h"
#include "humanfit/core/internal/option_checks.h"
#include "humanfit/core/mesh_normals.h"
#include "humanfit/core/shape_distance.h"
#include "humanfit/render/color_map.h"
#include "humanfit/render/png_io.h"

namespace humanfit {
namespace {

// A cloud's points drawn at most: a body covers about 9,000 pixels of one of the default
// preview's views, so more points draw the same picture (docs/performance.md).
constexpr int kMaxDrawnCloudPoints = 50000;

}  // namespace

void validatePreviewOptions(const PreviewOptions& options) {
  option_checks::requireAtLeast("PreviewOptions", "width", options.width, 1);
  option_checks::requireAtLeast("PreviewOptions", "height", options.height, 1);
  option_checks::requirePositive("PreviewOptions", "red_distance", options.red_distance);
}

Picture renderPreview(const PreviewInput& input, const PreviewOptions& options) {
  validatePreviewOptions(options);
  if (input.result_distances.size() != input.result.numVertices()) {
    throw Error("preview: " + std::to_string(input.result_distances.size()) + " distances for a result of " +
                std::to_string(input.result.numVertices()) + " vertices");
  }
  if (input.result.numFaces() == 0) throw Error("preview: the result has no faces");
  PictureSpec spec;
  spec.width = options.width;
  spec.height = options.height;
  spec.title = input.title;
  spec.frame = input.frame;
  PictureShape scan;
  if (input.scan.numFaces() == 0 && input.scan.numVertices() > kMaxDrawnCloudPoints) {
    scan.geometry.vertices = evenlyStridedRows(input.scan.vertices, kMaxDrawnCloudPoints);
    if (input.scan.hasNormals()) scan.geometry.normals = evenlyStridedRows(input.scan.normals, kMaxDrawnCloudPoints);
  } else {
    scan.geometry = input.scan;
    scan.geometry.colors.resize(0, 3);
  }
  PictureShape result;
  result.geometry = input.result;
  result.geometry.colors = distanceColors(input.result_distances, options.red_distance);
  spec.shapes = {scan, result};
  std::vector<PictureMarker> markers;
  for (const Eigen::Vector3d& landmark : input.landmarks) markers.push_back({landmark, {0, 200, 0}});
  for (ViewDirection view : options.views) {
    spec.panels.push_back({view, {0}, markers, "scan, " + viewDirectionName(view)});
    spec.panels.push_back({view, {1}, {}, "result, " + viewDirectionName(view)});
  }
  spec.color_bar = ColorBar{1000.0 * options.red_distance, "mm", "result: distance to the scan"};
  return renderPicture(spec);
}

PreviewInput fittedBodyPreview(const TriangleMesh& scan, const TriangleMesh& result,
                               const Eigen::Matrix3d& body_rotation, const std::vector<Eigen::Vector3d>& landmarks,
                               const std::string& title) {
  PreviewInput input;
  input.scan = scan;
  input.result = result;
  input.result_distances = distancesToShape(result.vertices, scan, {}, vertexNormals(result.vertices, result.faces));
  input.landmarks = landmarks;
  input.frame = ViewFrame::ofRotation(body_rotation);
  input.title = title;
  return input;
}

std::string previewTitle(const std::string& status, double mean_distance, double p95_distance,
                         const std::string& scan_name, const std::string& details) {
  char distances[96];
  std::snprintf(distances, sizeof distances, ": scan to result mean %.1f mm, p95 %.1f mm | ", 1000.0 * mean_distance,
                1000.0 * p95_distance);
  return status + distances + scan_name + (details.empty() ? "" : " | " + details);
}

PreviewFile writeFittedBodyPreview(const std::string& path, const TriangleMesh& scan, const TriangleMesh& result,
                                   const Eigen::Matrix3d& body_rotation, const std::vector<Eigen::Vector3d>& landmarks,
                                   const std::string& title, const PreviewOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const Picture picture = renderPreview(fittedBodyPreview(scan, result, body_rotation, landmarks, title), options);
  PreviewFile file;
  file.bytes = writePng(picture.image, path);
  file.width = picture.image.width();
  file.height = picture.image.height();
  file.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return file;
}

}  // namespace humanfit
