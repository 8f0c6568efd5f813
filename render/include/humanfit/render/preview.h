#pragma once
// The preview picture of a fit or registration (preview.png): the scan and the result side
// by side from the front, the side and the back, the result coloured by its distance to
// the scan (blue 0, red at red_distance and beyond) with the colour bar in millimetres,
// the landmarks marked on the scan, and a title line.
//
// Panels, left to right, per view: "scan, <view>" then "result, <view>". The scan is drawn
// grey (a cloud of more than 50,000 points as an evenly strided 50,000 of them, which look
// the same at this size); landmarks are green squares, hollow where the scan is in front of them (the head
// extremity often lies inside the mouth: extremities.h).

#include <string>
#include <vector>

#include "humanfit/core/mesh.h"
#include "humanfit/render/camera.h"
#include "humanfit/render/picture.h"

namespace humanfit {

struct PreviewInput {
  TriangleMesh scan;                       // metres; a mesh, or a point cloud (no faces)
  TriangleMesh result;                     // metres; the fitted or registered mesh
  Eigen::VectorXd result_distances;        // #result vertices: distance to the scan, metres
  std::vector<Eigen::Vector3d> landmarks;  // on the scan, metres
  ViewFrame frame;                         // the body's up and forward directions
  std::string title;
};

struct PreviewOptions {
  int width = 960, height = 440;
  double red_distance = 0.01;  // metres
  std::vector<ViewDirection> views = {ViewDirection::Front, ViewDirection::Side, ViewDirection::Back};
};

// Checks width and height >= 1 and red_distance finite and > 0; throws humanfit::Error
// naming the field. renderPreview calls it (renderPicture then checks the size fits the
// views).
void validatePreviewOptions(const PreviewOptions& options);

// Throws humanfit::Error when result_distances does not have one value per result vertex,
// when the result has no faces, or for the reasons of renderPicture.
Picture renderPreview(const PreviewInput& input, const PreviewOptions& options = {});

// The preview's input for a body fitted to a scan: the result's distances to the scan
// (core/shape_distance.h: to a mesh's surface; to a cloud within 2 cm along the cloud's
// normals, or the result's own vertex normals when the cloud has none) and the frame of
// the body's root rotation (ViewFrame::ofRotation).
// Inputs: scan and result in metres; landmarks on the scan in metres.
PreviewInput fittedBodyPreview(const TriangleMesh& scan, const TriangleMesh& result,
                               const Eigen::Matrix3d& body_rotation, const std::vector<Eigen::Vector3d>& landmarks,
                               const std::string& title);

// "<status>: scan to result mean 2.1 mm, p95 5.3 mm | <scan name>[ | <details>]", distances in
// metres.
std::string previewTitle(const std::string& status, double mean_distance, double p95_distance,
                         const std::string& scan_name, const std::string& details = "");

// What writing a preview took: the picture's size, the file's bytes, and the seconds from
// the distances to the file written.
struct PreviewFile {
  int width = 0, height = 0;
  std::size_t bytes = 0;
  double seconds = 0.0;
};

// fittedBodyPreview, renderPreview, then the PNG written atomically to `path`.
// Throws humanfit::Error as those do, or naming the file when it cannot be written.
PreviewFile writeFittedBodyPreview(const std::string& path, const TriangleMesh& scan, const TriangleMesh& result,
                                   const Eigen::Matrix3d& body_rotation, const std::vector<Eigen::Vector3d>& landmarks,
                                   const std::string& title, const PreviewOptions& options = {});

}  // namespace humanfit
