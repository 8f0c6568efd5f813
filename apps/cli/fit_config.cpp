#include "fit_config.h"

#include <fstream>
#include <sstream>
#include <type_traits>

#include "humanfit/bodymodel/internal/json_document.h"
#include "humanfit/core/error.h"

namespace humanfit::cli {

using nlohmann::json;

const char* const kConfigHelp =
    "--config FILE.json overrides FitOptions fields (fitting/include/humanfit/fitting/fitter.h) by name; "
    "keys: num_shape, fit_scale, distance_scale, model_to_scan_max_vertices, normal_threshold_degrees, "
    "shape_prior_weight, pose_prior_weight, joint_limits_weight, stiff_joint_prior_weight, stiff_joint_prefixes (a list "
    "of joint-name prefixes), finger_min_scan_points, finger_max_scan_points, partial, partial_support_distance, outliers, outliers_isolation_k, "
    "outliers_isolation_factor, outliers_model_to_scan_factor, outliers_cutoff_factor, "
    "outliers_min_cutoff, alignment_rotations, alignment_iterations, alignment_points, alignment_trial_points, "
    "num_threads; "
    "scan_to_model, model_to_scan, landmarks: objects with weight, loss, loss_sigma, point_to_plane (false for "
    "landmarks, which are points); "
    "stages: a list of objects with name, fit_pose, fit_shape, iterations, refresh_every, prior_scale, "
    "final_prior_scale, max_points, fit_fingers. "
    "An unknown key is an error.";

json readJsonFile(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw Error(path + ": cannot open the file");
  std::ostringstream text;
  text << file.rdbuf();
  return internal::parseJsonDocument(text.str(), path);
}

namespace {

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
      else if (key == "prior_scale") readField(value, field, stage.prior_scale);
      else if (key == "final_prior_scale") readField(value, field, stage.final_prior_scale);
      else if (key == "max_points") readField(value, field, stage.max_points);
      else if (key == "fit_fingers") readField(value, field, stage.fit_fingers);
      else {
        throw Error(at + ": unknown key '" + key +
                    "' (valid: name, fit_pose, fit_shape, iterations, refresh_every, prior_scale, final_prior_scale, "
                    "max_points, fit_fingers)");
      }
    }
    stages.push_back(stage);
  }
  return stages;
}

}  // namespace

void applyFitConfig(const json& config, const std::string& where, FitOptions& options) {
  if (!config.is_object()) throw Error(where + ": expected a JSON object of FitOptions fields");
  for (const auto& [key, value] : config.items()) {
    const std::string at = where + ": " + key;
    if (key == "num_shape") readField(value, at, options.num_shape);
    else if (key == "fit_scale") readField(value, at, options.fit_scale);
    else if (key == "distance_scale") readField(value, at, options.distance_scale);
    else if (key == "model_to_scan_max_vertices") readField(value, at, options.model_to_scan_max_vertices);
    else if (key == "normal_threshold_degrees") readField(value, at, options.normal_threshold_degrees);
    else if (key == "shape_prior_weight") readField(value, at, options.shape_prior_weight);
    else if (key == "pose_prior_weight") readField(value, at, options.pose_prior_weight);
    else if (key == "joint_limits_weight") readField(value, at, options.joint_limits_weight);
    else if (key == "stiff_joint_prior_weight") readField(value, at, options.stiff_joint_prior_weight);
    else if (key == "stiff_joint_prefixes") readField(value, at, options.stiff_joint_prefixes);
    else if (key == "outliers_cutoff_factor") readField(value, at, options.outliers_cutoff_factor);
    else if (key == "outliers_min_cutoff") readField(value, at, options.outliers_min_cutoff);
    else if (key == "alignment_trial_points") readField(value, at, options.alignment_trial_points);
    else if (key == "finger_min_scan_points") readField(value, at, options.finger_min_scan_points);
    else if (key == "finger_max_scan_points") readField(value, at, options.finger_max_scan_points);
    else if (key == "partial") readField(value, at, options.partial);
    else if (key == "partial_support_distance") readField(value, at, options.partial_support_distance);
    else if (key == "outliers") readField(value, at, options.outliers);
    else if (key == "outliers_model_to_scan_factor") readField(value, at, options.outliers_model_to_scan_factor);
    else if (key == "outliers_isolation_k") readField(value, at, options.outliers_isolation_k);
    else if (key == "outliers_isolation_factor") readField(value, at, options.outliers_isolation_factor);
    else if (key == "alignment_rotations") readField(value, at, options.alignment_rotations);
    else if (key == "alignment_iterations") readField(value, at, options.alignment_iterations);
    else if (key == "alignment_points") readField(value, at, options.alignment_points);
    else if (key == "num_threads") readField(value, at, options.num_threads);
    else if (key == "scan_to_model") readDataTerm(value, at, options.scan_to_model);
    else if (key == "model_to_scan") readDataTerm(value, at, options.model_to_scan);
    else if (key == "landmarks") readDataTerm(value, at, options.landmarks);
    else if (key == "stages") options.stages = readStages(value, at);
    else throw Error(where + ": unknown key '" + key + "'; " + kConfigHelp);
  }
}

FitOptions readFitConfig(const std::string& path) {
  FitOptions options;
  applyFitConfig(readJsonFile(path), path, options);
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

}  // namespace humanfit::cli
