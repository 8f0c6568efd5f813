// `humanfit fit`: fit the body model to a scan and write, into OUTDIR,
//   params.json    shape (betas), pose by joint name -> axis-angle [x, y, z] (the layout of
//                  a --pose file), translation [x, y, z] (metres), scale
//   fitted.ply     the fitted body (model vertices and faces)
//   residuals.ply  the scan points coloured by their distance to the fitted surface (blue at
//                  0, through purple, red at 2 cm or more), the distance in metres also as
//                  the scalar vertex property "distance"
//   report.json    per stage: name, initial and final cost, iterations, correspondence
//                  updates, seconds; the initial alignment's seconds; scan-to-fit distance
//                  statistics (metres)
// Every input is read and the whole fit runs before OUTDIR is created, so bad input leaves
// no files (an empty scan or one with NaNs is refused by readPointCloud, an unknown landmark
// vertex or config key here, a scan in the wrong units by the fitter); each file is written
// atomically.
#include <algorithm>
#include <cmath>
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
#include "humanfit/core/atomic_file.h"
#include "humanfit/core/error.h"
#include "humanfit/core/mesh_io.h"
#include "humanfit/fitting/fitter.h"
#include "progress_printer.h"

namespace humanfit::cli {
namespace {

using nlohmann::json;

// Residuals at or beyond this distance (metres) are drawn fully red.
constexpr double kRedDistance = 0.02;

const char* const kConfigHelp =
    "--config FILE.json overrides FitOptions fields (fitting/include/humanfit/fitting/fitter.h) by name; "
    "keys: num_shape, fit_scale, distance_scale, model_to_scan_max_vertices, normal_threshold_degrees, "
    "shape_prior_weight, pose_prior_weight, joint_limits_weight, partial, outliers, "
    "outliers_model_to_scan_factor, alignment_rotations, alignment_iterations, alignment_points, num_threads; "
    "scan_to_model, model_to_scan, landmarks: objects with weight, loss, loss_sigma, point_to_plane; "
    "stages: a list of objects with name, fit_pose, fit_shape, iterations, refresh_every. "
    "An unknown key is an error.";

struct FitArguments {
  std::string scan;
  std::string output_directory;
  std::string model_path;
  std::string landmarks_file;
  std::string config_file;
  bool partial = false;
};

json readJsonFile(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw Error(path + ": cannot open the file");
  try {
    return json::parse(file);
  } catch (const json::parse_error& error) {
    throw Error(path + ": not valid JSON (" + error.what() + ")");
  }
}

// Reads value (a JSON value at `where`) into `field`, or throws naming `where` and the type.
template <typename T>
void readField(const json& value, const std::string& where, T& field) {
  const bool ok = std::is_same<T, bool>::value ? value.is_boolean()
                  : std::is_same<T, std::string>::value ? value.is_string()
                  : std::is_integral<T>::value ? value.is_number_integer()
                                                : value.is_number();
  if (!ok) {
    const char* expected = std::is_same<T, bool>::value ? "true or false"
                           : std::is_same<T, std::string>::value ? "a string"
                           : std::is_integral<T>::value ? "an integer"
                                                         : "a number";
    throw Error(where + ": expected " + expected + ", got " + value.dump());
  }
  field = value.get<T>();
}

void readDataTerm(const json& object, const std::string& where, DataTermOptions& term) {
  if (!object.is_object()) throw Error(where + ": expected an object, got " + object.dump());
  for (const auto& [key, value] : object.items()) {
    const std::string at = where + "." + key;
    if (key == "weight") readField(value, at, term.weight);
    else if (key == "loss") readField(value, at, term.loss);
    else if (key == "loss_sigma") readField(value, at, term.loss_sigma);
    else if (key == "point_to_plane") readField(value, at, term.point_to_plane);
    else throw Error(where + ": unknown key '" + key + "' (valid: weight, loss, loss_sigma, point_to_plane)");
  }
}

std::vector<FitStageOptions> readStages(const json& list, const std::string& where) {
  if (!list.is_array()) throw Error(where + ": expected a list of stage objects, got " + list.dump());
  std::vector<FitStageOptions> stages;
  for (size_t n = 0; n < list.size(); ++n) {
    const std::string at = where + "[" + std::to_string(n) + "]";
    if (!list[n].is_object()) throw Error(at + ": expected an object, got " + list[n].dump());
    FitStageOptions stage;
    for (const auto& [key, value] : list[n].items()) {
      const std::string field = at + "." + key;
      if (key == "name") readField(value, field, stage.name);
      else if (key == "fit_pose") readField(value, field, stage.fit_pose);
      else if (key == "fit_shape") readField(value, field, stage.fit_shape);
      else if (key == "iterations") readField(value, field, stage.iterations);
      else if (key == "refresh_every") readField(value, field, stage.refresh_every);
      else throw Error(at + ": unknown key '" + key + "' (valid: name, fit_pose, fit_shape, iterations, refresh_every)");
    }
    stages.push_back(stage);
  }
  return stages;
}

// FitOptions with the fields a --config file names replaced (kConfigHelp lists the keys).
FitOptions readFitConfig(const std::string& path) {
  FitOptions options;
  const json config = readJsonFile(path);
  if (!config.is_object()) throw Error(path + ": expected a JSON object of FitOptions fields");
  for (const auto& [key, value] : config.items()) {
    const std::string at = path + ": " + key;
    if (key == "num_shape") readField(value, at, options.num_shape);
    else if (key == "fit_scale") readField(value, at, options.fit_scale);
    else if (key == "distance_scale") readField(value, at, options.distance_scale);
    else if (key == "model_to_scan_max_vertices") readField(value, at, options.model_to_scan_max_vertices);
    else if (key == "normal_threshold_degrees") readField(value, at, options.normal_threshold_degrees);
    else if (key == "shape_prior_weight") readField(value, at, options.shape_prior_weight);
    else if (key == "pose_prior_weight") readField(value, at, options.pose_prior_weight);
    else if (key == "joint_limits_weight") readField(value, at, options.joint_limits_weight);
    else if (key == "partial") readField(value, at, options.partial);
    else if (key == "outliers") readField(value, at, options.outliers);
    else if (key == "outliers_model_to_scan_factor") readField(value, at, options.outliers_model_to_scan_factor);
    else if (key == "alignment_rotations") readField(value, at, options.alignment_rotations);
    else if (key == "alignment_iterations") readField(value, at, options.alignment_iterations);
    else if (key == "alignment_points") readField(value, at, options.alignment_points);
    else if (key == "num_threads") readField(value, at, options.num_threads);
    else if (key == "scan_to_model") readDataTerm(value, at, options.scan_to_model);
    else if (key == "model_to_scan") readDataTerm(value, at, options.model_to_scan);
    else if (key == "landmarks") readDataTerm(value, at, options.landmarks);
    else if (key == "stages") options.stages = readStages(value, at);
    else throw Error(path + ": unknown key '" + key + "'; " + kConfigHelp);
  }
  return options;
}

// Landmarks file: {"VERTEX": [x, y, z], ...}, VERTEX a model vertex index, the position in
// the scan's coordinates (metres).
std::map<int, Eigen::Vector3d> readLandmarks(const std::string& path, const BodyModel& model) {
  const json landmarks = readJsonFile(path);
  if (!landmarks.is_object()) {
    throw Error(path + ": expected an object {\"model vertex index\": [x, y, z], ...}, got " + landmarks.dump());
  }
  std::map<int, Eigen::Vector3d> result;
  for (const auto& [key, value] : landmarks.items()) {
    size_t used = 0;
    int vertex = -1;
    try {
      vertex = std::stoi(key, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != key.size() || key.empty()) throw Error(path + ": key '" + key + "' is not a model vertex index");
    if (vertex < 0 || vertex >= model.numVertices()) {
      throw Error(path + ": landmark vertex " + key + " does not exist (the model has " +
                  std::to_string(model.numVertices()) + " vertices, 0.." + std::to_string(model.numVertices() - 1) +
                  ")");
    }
    if (!value.is_array() || value.size() != 3 || !value[0].is_number() || !value[1].is_number() ||
        !value[2].is_number()) {
      throw Error(path + ": landmark " + key + ": expected [x, y, z] (three numbers), got " + value.dump());
    }
    result[vertex] = Eigen::Vector3d(value[0].get<double>(), value[1].get<double>(), value[2].get<double>());
  }
  return result;
}

json reportJson(const FitArguments& arguments, const std::string& model_path, const FitResult& fit) {
  json report;
  report["scan"] = arguments.scan;
  report["model"] = model_path;
  report["alignment_seconds"] = fit.alignment_seconds;
  report["stages"] = json::array();
  for (const FitStageReport& stage : fit.stages) {
    report["stages"].push_back({{"name", stage.name},
                                {"initial_cost", stage.initial_cost},
                                {"final_cost", stage.final_cost},
                                {"iterations", stage.iterations},
                                {"refreshes", stage.refreshes},
                                {"seconds", stage.seconds}});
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
                         {"p99", quantile(0.99)},
                         {"max", sorted.back()}};
  return report;
}

// Blue (distance 0) to red (kRedDistance and beyond), linearly.
PointCloud residualCloud(const Points& points, const Eigen::VectorXd& distances) {
  PointCloud cloud;
  cloud.points = points;
  cloud.colors.resize(points.rows(), 3);
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const double t = std::min(1.0, distances[i] / kRedDistance);
    cloud.colors.row(i) << static_cast<unsigned char>(std::lround(255.0 * t)), 0,
        static_cast<unsigned char>(std::lround(255.0 * (1.0 - t)));
  }
  cloud.scalars["distance"] = distances;
  return cloud;
}

void writeJson(const std::string& path, const json& value) {
  writeFileAtomically(path, [&](std::ostream& out) { out << value.dump(2) << "\n"; });
}

void fitScan(const FitArguments& arguments) {
  const PointCloud scan = readPointCloud(arguments.scan);
  FitOptions options = arguments.config_file.empty() ? FitOptions() : readFitConfig(arguments.config_file);
  if (arguments.partial) options.partial = true;
  const std::string model_path = modelPathOrDefault(arguments.model_path);
  const BodyModel model = loadBodyModel(model_path);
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
  writeJson((directory / "params.json").string(), bodyParametersToJson(model, fit.parameters));
  writeMesh(fit.mesh, (directory / "fitted.ply").string());
  writePointCloud(residualCloud(scan.points, fit.residual_distances), (directory / "residuals.ply").string());
  writeJson((directory / "report.json").string(), reportJson(arguments, model_path, fit));
  std::cout << fit.summary() << "wrote params.json, fitted.ply, residuals.ply and report.json to "
            << arguments.output_directory << "\n";
}

}  // namespace

void addFitCommand(CLI::App& app) {
  auto arguments = std::make_shared<FitArguments>();
  CLI::App* fit = app.add_subcommand(
      "fit",
      "Fit the body model (shape, pose, translation) to a scan; writes OUTDIR/params.json, fitted.ply, "
      "residuals.ply (scan points coloured blue 0 -> red >= 2 cm by distance to the fit, with a 'distance' "
      "property) and report.json (per-stage cost, iterations, seconds; distance statistics)");
  fit->footer(kConfigHelp);
  fit->add_option("SCAN", arguments->scan, "Scan in metres: .ply, .xyz, .obj or .off (points; normals used if present)")
      ->required()
      ->check(CLI::ExistingFile);
  fit->add_option("-o,--output", arguments->output_directory, "Output folder (created if missing)")->required();
  fit->add_option("--model", arguments->model_path, "Body model .npz (default: the build's default model or $HUMANFIT_MODEL)");
  fit->add_option("--landmarks", arguments->landmarks_file,
                  "Landmarks JSON: {\"MODEL_VERTEX_INDEX\": [x, y, z], ...}, positions in the scan's frame (metres)")
      ->check(CLI::ExistingFile);
  fit->add_flag("--partial", arguments->partial, "Partial scan (single view, cropped): no model-to-scan term");
  fit->add_option("--config", arguments->config_file, "FitOptions overrides as JSON (see below)")
      ->check(CLI::ExistingFile);
  fit->callback([arguments] { fitScan(*arguments); });
}

}  // namespace humanfit::cli
