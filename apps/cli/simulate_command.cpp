// `humanfit simulate`: turn a posed body into a virtual scan (uniform surface samples,
// depth views or a remeshed surface) and write it with its ground truth:
//   SCAN.ply         the scan (points; a mesh with --remesh); normals only with --normals
//   SCAN.truth.json  body parameters (shape, pose by joint name, translation, scale), the
//                    scanner options and seed, camera positions, hole centres
//   SCAN.truth.txt   one line per scan point: source face and barycentric coordinates on
//                    the posed model mesh (-1 for outliers), and for depth views the view
//                    and its sensor position
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "bvh_body.h"
#include "commands.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/pose_io.h"
#include "humanfit/core/atomic_file.h"
#include "humanfit/core/error.h"
#include "humanfit/core/mesh_io.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "humanfit/core/json_file.h"

namespace humanfit::cli {
namespace {

struct SimulateArguments {
  std::string model_path;
  std::string shape;
  std::string pose_file;
  std::string output;
  VirtualScanOptions options;
  uint64_t random_pose_seed = 0;
  int views = 0;
  int remesh = 0;
  std::vector<int> resolution;
  BvhBodyArguments bvh;
  // Which of the optional choices were given.
  bool has_random_pose = false;
  bool has_views = false;
  bool has_remesh = false;
};

// "scan.ply" -> "scan"; the truth files go beside the scan.
std::string truthStem(const std::string& output) {
  const size_t slash = output.find_last_of('/');
  const size_t dot = output.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return output;
  return output.substr(0, dot);
}

nlohmann::json row(const Points& points, Eigen::Index i) {
  return nlohmann::json::array({points(i, 0), points(i, 1), points(i, 2)});
}

nlohmann::json truthJson(const BodyModel& model, const std::string& model_path, const SimulateArguments& arguments,
                         const VirtualScan& scan, const std::string& correspondence_file) {
  const VirtualScanOptions& o = scan.options;
  nlohmann::json truth;
  truth["model"] = model_path;
  // shape, pose (the layout of a --pose file), translation, scale: as in params.json.
  truth.update(bodyParametersToJson(model, scan.parameters));
  if (arguments.has_random_pose) truth["random_pose_seed"] = arguments.random_pose_seed;
  if (!arguments.pose_file.empty()) truth["pose_file"] = arguments.pose_file;
  if (!arguments.bvh.bvh.empty()) {
    truth["bvh_file"] = arguments.bvh.bvh;
    truth["bvh_frame"] = arguments.bvh.frame;
  }
  truth["seed"] = o.seed;
  truth["options"] = {{"mode", scanModeName(o.mode)},
                      {"num_points", o.num_points},
                      {"num_views", o.partial ? 1 : o.num_views},
                      {"partial", o.partial},
                      {"camera_distance", o.camera_distance},
                      {"camera_height_fraction", o.camera_height_fraction},
                      {"image_width", o.image_width},
                      {"image_height", o.image_height},
                      {"vertical_field_of_view_degrees", o.vertical_field_of_view_degrees},
                      {"max_incidence_degrees", o.max_incidence_degrees},
                      {"remesh_vertices", o.remesh_vertices},
                      {"noise_mm", o.noise_mm},
                      {"outlier_fraction", o.outlier_fraction},
                      {"outlier_box_margin", o.outlier_box_margin},
                      {"num_holes", o.num_holes},
                      {"hole_radius", o.hole_radius},
                      {"include_normals", o.include_normals}};
  truth["scan"] = {{"points", scan.numPoints()}, {"outliers", scan.num_outliers}, {"faces", scan.faces.rows()}};
  truth["views"] = nlohmann::json::array();
  for (Eigen::Index v = 0; v < scan.view_positions.rows(); ++v) truth["views"].push_back(row(scan.view_positions, v));
  truth["holes"] = nlohmann::json::array();
  for (Eigen::Index h = 0; h < scan.hole_centres.rows(); ++h) {
    truth["holes"].push_back({{"centre", row(scan.hole_centres, h)}, {"normal", row(scan.hole_normals, h)}});
  }
  truth["correspondences"] = correspondence_file;
  return truth;
}

void writeCorrespondences(const VirtualScan& scan, const std::string& scan_path, std::ostream& out) {
  const bool depth = scan.sensor_positions.rows() > 0;
  out << "# humanfit simulate ground truth for " << scan_path << ": one line per scan point, in its order\n"
      << "# face b0 b1 b2" << (depth ? " view sensor_x sensor_y sensor_z" : "")
      << ": the noise-free point is b0 v[f0] + b1 v[f1] + b2 v[f2] on the posed model mesh (face = row of the "
         "model's faces); face -1: outlier\n";
  char line[256];
  for (int i = 0; i < scan.numPoints(); ++i) {
    int length =
        std::snprintf(line, sizeof line, "%d %.17g %.17g %.17g", scan.source_faces[i], scan.source_barycentric(i, 0),
                      scan.source_barycentric(i, 1), scan.source_barycentric(i, 2));
    if (depth) {
      length += std::snprintf(line + length, sizeof line - length, " %d %.17g %.17g %.17g", scan.view_indices[i],
                              scan.sensor_positions(i, 0), scan.sensor_positions(i, 1), scan.sensor_positions(i, 2));
    }
    out.write(line, length);
    out.put('\n');
  }
}

void simulate(SimulateArguments arguments) {
  VirtualScanOptions& options = arguments.options;
  if (arguments.has_remesh) {
    options.mode = ScanMode::RemeshedSurface;
    options.remesh_vertices = arguments.remesh;
  } else if (arguments.has_views || options.partial) {
    options.mode = ScanMode::DepthViews;
    if (arguments.has_views) options.num_views = arguments.views;
  }
  if (!arguments.resolution.empty()) {
    options.image_width = arguments.resolution[0];
    options.image_height = arguments.resolution[1];
  }
  validateVirtualScanOptions(options);  // before the model is loaded

  const std::string model_path = modelPathOrDefault(arguments.model_path);
  const BodyModel model = loadBodyModel(model_path);
  BodyParameters parameters = BodyParameters::restPose(model);
  if (arguments.has_random_pose) parameters = randomPlausibleBody(model, arguments.random_pose_seed);
  if (!arguments.bvh.bvh.empty()) parameters = bodyFromBvh(model, arguments.bvh, std::cout);
  if (!arguments.shape.empty()) parameters.shape = parseShapeList(model, arguments.shape);
  if (!arguments.pose_file.empty()) parameters.pose = readPoseJson(model, arguments.pose_file);

  const VirtualScan scan = virtualScanOfBody(model, parameters, options);
  const std::string stem = truthStem(arguments.output);
  const std::string json_path = stem + ".truth.json";
  const std::string text_path = stem + ".truth.txt";
  const size_t slash = text_path.find_last_of('/');
  const std::string text_name = slash == std::string::npos ? text_path : text_path.substr(slash + 1);
  writeJsonFile(json_path, truthJson(model, model_path, arguments, scan, text_name));
  writeFileAtomically(text_path, [&](std::ostream& out) { writeCorrespondences(scan, arguments.output, out); });
  if (options.mode == ScanMode::RemeshedSurface) {
    writeMesh(scan.mesh(), arguments.output);
  } else {
    writePointCloud(scan.cloud, arguments.output);
  }
  std::cout << "simulated " << scanModeName(options.mode) << " scan: " << scan.numPoints()
            << (options.mode == ScanMode::RemeshedSurface
                    ? " vertices, " + std::to_string(scan.faces.rows()) + " faces"
                    : " points (" + std::to_string(scan.num_outliers) + " outliers)");
  if (options.mode == ScanMode::DepthViews) {
    std::cout << " from " << scan.view_positions.rows() << (scan.view_positions.rows() == 1 ? " view" : " views");
  }
  std::cout << ", noise " << options.noise_mm << " mm, " << options.num_holes << " holes, seed " << options.seed << "\n"
            << "wrote " << arguments.output << ", " << json_path << ", " << text_path << "\n";
}

}  // namespace

void addSimulateCommand(CLI::App& app) {
  auto arguments = std::make_shared<SimulateArguments>();
  VirtualScanOptions& options = arguments->options;
  CLI::App* simulate_command = app.add_subcommand(
      "simulate",
      "Scan a posed body virtually (uniform surface samples by default; depth-camera views with --views or "
      "--partial; a remeshed surface with --remesh) with noise, outliers and holes, and write the scan and its "
      "ground truth (SCAN.truth.json: parameters and options; SCAN.truth.txt: source face and barycentric "
      "coordinates of every point)");
  simulate_command->add_option("MODEL", arguments->model_path,
                               "Body model .npz; default: the model the build made, or $HUMANFIT_MODEL");
  simulate_command->add_option("--shape", arguments->shape,
                               "Comma-separated shape coefficients (betas, in standard deviations), e.g. 1.5,-0.5");
  auto* pose =
      simulate_command
          ->add_option("--pose", arguments->pose_file,
                       "JSON file mapping joint names to axis-angle [x, y, z] (radians, relative to the parent)")
          ->check(CLI::ExistingFile);
  auto* random_pose =
      simulate_command
          ->add_option(
              "--random-pose", arguments->random_pose_seed,
              "Random plausible body from this seed: betas ~ N(0, 0.8^2) clipped to +-2, pose from half the "
              "default pose prior's spread within the joint limits, random heading about +Y (--shape overrides "
              "the betas)")
          ->excludes(pose);
  addBvhBodyOptions(*simulate_command, arguments->bvh)->excludes(pose)->excludes(random_pose);
  simulate_command->add_option("-o,--output", arguments->output, "Output scan (.ply; .xyz, .obj, .off also work)")
      ->required();
  auto* points = simulate_command->add_option("--points", options.num_points, "Surface samples (outliers included)")
                     ->check(CLI::Range(1, 100000000))
                     ->capture_default_str();
  auto* views = simulate_command
                    ->add_option("--views", arguments->views,
                                 "Depth views on a horizontal ring around the body, the first in front")
                    ->check(CLI::Range(1, 1000))
                    ->excludes(points);
  simulate_command->add_flag("--partial", options.partial, "A single depth view from the front")->excludes(points);
  auto* remesh = simulate_command
                     ->add_option("--remesh", arguments->remesh,
                                  "Write a remeshed surface of about this many vertices instead of points")
                     ->check(CLI::Range(4, 10000000))
                     ->excludes(points)
                     ->excludes(views);
  simulate_command->add_option("--noise-mm", options.noise_mm,
                               "Gaussian noise standard deviation in millimetres (along the ray for depth views, along "
                               "the normal otherwise)");
  simulate_command->add_option("--outliers", options.outlier_fraction,
                               "Fraction of the points that are outliers, in [0, 1)");
  simulate_command->add_option(
      "--near-outliers", options.near_surface_outlier_share,
      "Share of the outliers put 20..100 mm off the surface along the ray or normal, in [0, 1]");
  simulate_command->add_option("--holes", options.num_holes, "Patches removed from the surface");
  simulate_command->add_option("--hole-radius", options.hole_radius, "Radius of each hole in metres")
      ->capture_default_str();
  simulate_command
      ->add_option("--camera-distance", options.camera_distance,
                   "Depth cameras' distance from the body's vertical axis, metres")
      ->capture_default_str();
  simulate_command
      ->add_option("--resolution", arguments->resolution, "Depth image WIDTH HEIGHT in pixels (default 640 480)")
      ->expected(2);
  simulate_command->add_flag("--normals", options.include_normals,
                             "Also write the true surface normals (real scanners deliver none)");
  simulate_command->add_option("--seed", options.seed, "Seed of the scanner's random draws")->capture_default_str();
  simulate_command->callback([arguments, random_pose, views, remesh] {
    arguments->has_random_pose = random_pose->count() > 0;
    arguments->has_views = views->count() > 0;
    arguments->has_remesh = remesh->count() > 0;
    simulate(*arguments);
  });
}

}  // namespace humanfit::cli
