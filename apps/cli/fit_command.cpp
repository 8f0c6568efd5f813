// `humanfit fit`: fit the body model to a scan and write, into OUTDIR,
//   params.json    shape (betas), pose by joint name -> axis-angle [x, y, z] (the layout of
//                  a --pose file), translation [x, y, z] (metres), scale
//   fitted.ply     the fitted body (model vertices and faces)
//   residuals.ply  the scan points coloured by their distance to the fitted surface (blue at
//                  0, through purple, red at 2 cm or more), the distance in metres also as
//                  the scalar vertex property "distance"
//   preview.png    the scan and the fit side by side from the front, the side and the
//                  back, the fit coloured by its distance to the scan (blue 0, red 1 cm or
//                  more), given landmarks marked (render/preview.h); not with --no-preview
//   report.json    per stage: name, initial and final cost, iterations, correspondence
//                  updates, seconds; the initial alignment's seconds; scan-to-fit distance
//                  statistics (metres); the preview's size, bytes and seconds
// Every input is read and the whole fit runs before OUTDIR is created, so bad input leaves
// no files (an empty scan or one with NaNs is refused by readPointCloud, an unknown landmark
// vertex or config key here, a scan in the wrong units by the fitter); each file is written
// atomically.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <type_traits>

#include "commands.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/pose_io.h"
#include "humanfit/bodymodel/pose_prior.h"
#include "humanfit/bodymodel/rotation.h"
#include "humanfit/core/error.h"
#include "humanfit/core/mesh_io.h"
#include "humanfit/fitting/fitter.h"
#include "humanfit/registration/registration.h"
#include "humanfit/render/color_map.h"
#include "humanfit/render/preview.h"
#include "humanfit/core/json_file.h"
#include "fit_config.h"
#include "progress_printer.h"
#include "scan_file.h"

namespace humanfit::cli {
namespace {

using nlohmann::json;

// Residuals at or beyond this distance (metres) are drawn fully red.
constexpr double kRedDistance = 0.02;

struct FitArguments {
  std::string scan;
  std::string output_directory;
  std::string model_path;
  std::string landmarks_file;
  std::string config_file;
  std::string pose_prior_file;
  bool partial = false;
  bool outliers = false;
  bool no_preview = false;
};

json reportJson(const FitArguments& arguments, const std::string& model_path, const FitResult& fit,
                const json& preview) {
  json report;
  report["scan"] = arguments.scan;
  report["model"] = model_path;
  report["alignment_seconds"] = fit.alignment_seconds;
  report["isolated_points"] = fit.isolated_points;
  report["stages"] = json::array();
  for (const FitStageReport& stage : fit.stages) {
    report["stages"].push_back({{"name", stage.name},
                                {"initial_cost", stage.initial_cost},
                                {"final_cost", stage.final_cost},
                                {"iterations", stage.iterations},
                                {"refreshes", stage.refreshes},
                                {"seconds", stage.seconds},
                                {"detail", stage.detail}});
  }
  const Eigen::VectorXd& d = fit.residual_distances;
  std::vector<double> sorted(d.data(), d.data() + d.size());
  std::sort(sorted.begin(), sorted.end());
  const auto quantile = [&](double q) { return sorted[static_cast<size_t>(q * (sorted.size() - 1))]; };
  report["residuals"] = {{"unit", "metres"},
                         {"points", d.size()},
                         {"mean", d.mean()},
                         {"rms", std::sqrt(d.squaredNorm() / d.size())},
                         {"median", quantile(0.5)},
                         {"p90", quantile(0.9)},
                         {"p95", distanceStatistics(d).p95},  // as the preview's title
                         {"p99", quantile(0.99)},
                         {"max", sorted.back()}};
  report["preview"] = preview;
  return report;
}

// Blue (distance 0) to red (kRedDistance and beyond), linearly.
PointCloud residualCloud(const Points& points, const Eigen::VectorXd& distances) {
  PointCloud cloud;
  cloud.points = points;
  cloud.colors = distanceColors(distances, kRedDistance);
  cloud.scalars["distance"] = distances;
  return cloud;
}

// Writes preview.png and returns report.json's "preview": its size, bytes and seconds.
json writeFitPreview(const std::string& path, const FitArguments& arguments, const PointCloud& scan,
                     const Triangles& faces, const FitInput& input, const FitResult& fit) {
  TriangleMesh shape;
  shape.vertices = scan.points;
  shape.faces = faces;
  shape.normals = scan.normals;
  std::vector<Eigen::Vector3d> landmarks;
  for (const auto& [vertex, position] : input.landmarks) landmarks.push_back(position);
  const DistanceStatistics residuals = distanceStatistics(fit.residual_distances);
  const std::string title =
      previewTitle("fit", residuals.mean, residuals.p95, std::filesystem::path(arguments.scan).filename().string());
  const PreviewFile file =
      writeFittedBodyPreview(path, shape, fit.mesh, axisAngleToRotation(fit.parameters.pose.data()), landmarks, title);
  return {{"file", "preview.png"},
          {"width", file.width},
          {"height", file.height},
          {"bytes", file.bytes},
          {"seconds", file.seconds}};
}

void fitScan(const FitArguments& arguments) {
  Triangles faces;
  const PointCloud scan = readScanFile(arguments.scan, faces);
  FitOptions options = arguments.config_file.empty() ? FitOptions() : readFitConfig(arguments.config_file);
  if (arguments.partial) options.partial = true;
  if (arguments.outliers) options.outliers = true;
  const std::string model_path = modelPathOrDefault(arguments.model_path);
  const BodyModel model = loadBodyModel(model_path);
  if (!arguments.pose_prior_file.empty()) {
    options.pose_prior = std::make_shared<GaussianPosePrior>(readPosePriorJson(model, arguments.pose_prior_file));
  }
  FitInput input;
  input.points = scan.points;
  input.normals = scan.normals;
  if (!arguments.landmarks_file.empty()) input.landmarks = readLandmarks(arguments.landmarks_file, model);

  const Fitter fitter(model, options);
  FitResult fit;
  try {
    ProgressPrinter progress;
    fit = fitter.fit(input, progress.callback());
  } catch (const Error& error) {
    throw Error(arguments.scan + ": " + error.what());
  }

  const std::filesystem::path directory(arguments.output_directory);
  std::filesystem::create_directories(directory);
  writeJsonFile((directory / "params.json").string(), bodyParametersToJson(model, fit.parameters));
  writeMesh(fit.mesh, (directory / "fitted.ply").string());
  writePointCloud(residualCloud(scan.points, fit.residual_distances), (directory / "residuals.ply").string());
  // A preview that fails is reported, not fatal: the fit's outputs are kept.
  json preview = {{"file", nullptr}, {"reason", "turned off"}};
  std::filesystem::remove(directory / "preview.png");  // an older run's picture
  if (!arguments.no_preview) {
    try {
      preview = writeFitPreview((directory / "preview.png").string(), arguments, scan, faces, input, fit);
    } catch (const Error& error) {
      preview = {{"file", nullptr}, {"error", error.what()}};
      std::cerr << "humanfit: warning: no preview.png: " << error.what() << "\n";
    }
  }
  writeJsonFile((directory / "report.json").string(), reportJson(arguments, model_path, fit, preview));
  char preview_note[64] = "";
  if (preview["file"].is_string()) {
    std::snprintf(preview_note, sizeof preview_note, "preview.png (%.2f s), ", preview["seconds"].get<double>());
  }
  std::cout << fit.summary() << "wrote params.json, fitted.ply, residuals.ply, " << preview_note << "report.json to "
            << arguments.output_directory << "\n";
}

}  // namespace

void addFitCommand(CLI::App& app) {
  auto arguments = std::make_shared<FitArguments>();
  CLI::App* fit = app.add_subcommand(
      "fit",
      "Fit the body model (shape, pose, translation) to a scan; writes OUTDIR/params.json, fitted.ply, "
      "residuals.ply (scan points coloured blue 0 -> red >= 2 cm by distance to the fit, with a 'distance' "
      "property), preview.png (scan and fit side by side) and report.json (per-stage cost, iterations, seconds; "
      "distance statistics)");
  fit->footer(kConfigHelp);
  fit->add_option("SCAN", arguments->scan,
                  std::string("Scan in metres (points; normals used if present): ") + kReadFormats +
                      "; FBX, COLLADA and 3MF files are converted to metres from the unit they state")
      ->required()
      ->check(CLI::ExistingFile);
  fit->add_option("-o,--output", arguments->output_directory, "Output folder (created if missing)")->required();
  fit->add_option("--model", arguments->model_path,
                  "Body model .npz (default: the build's default model or $HUMANFIT_MODEL)");
  fit->add_option("--landmarks", arguments->landmarks_file,
                  "Landmarks JSON: {\"MODEL_VERTEX_INDEX\": [x, y, z], ...}, positions in the scan's frame (metres)")
      ->check(CLI::ExistingFile);
  fit->add_flag("--partial", arguments->partial,
                "Partial scan (single view, cropped): the scan pulls the model, the model is not pulled to the scan "
                "(or, with the config key partial_support_distance, only where the scan is that near)");
  fit->add_flag("--no-preview", arguments->no_preview,
                "Do not draw OUTDIR/preview.png (the scan and the fit from the front, side and back, the fit "
                "coloured blue 0 -> red >= 1 cm by distance to the scan)");
  fit->add_flag("--outliers", arguments->outliers,
                "Scan with gross outliers (scattered points): isolated points are set aside (counted as "
                "isolated_points in report.json) and long pairs trimmed");
  fit->add_option("--pose-prior", arguments->pose_prior_file,
                  "Pose prior JSON (humanfit model pose-prior) instead of the hand-set default")
      ->check(CLI::ExistingFile);
  fit->add_option("--config", arguments->config_file, "FitOptions overrides as JSON (see below)")
      ->check(CLI::ExistingFile);
  fit->callback([arguments] { fitScan(*arguments); });
}

}  // namespace humanfit::cli
