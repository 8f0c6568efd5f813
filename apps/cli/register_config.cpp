#include "register_config.h"

#include "fit_config.h"
#include "humanfit/core/error.h"

namespace humanfit::cli {
namespace {

using nlohmann::json;

void requireObject(const json& value, const std::string& where) {
  if (!value.is_object()) throw Error(where + ": expected an object, got " + value.dump());
}

void applyPreprocess(const json& config, const std::string& where, PreprocessOptions& options) {
  requireObject(config, where);
  for (const auto& [key, value] : config.items()) {
    const std::string at = where + "." + key;
    if (key == "scale_mode") {
      std::string name;
      readField(value, at, name);
      options.scale_mode = parseScaleMode(name);
    } else if (key == "duplicate_distance") readField(value, at, options.duplicate_distance);
    else if (key == "min_component_fraction") readField(value, at, options.min_component_fraction);
    else if (key == "working_vertices") readField(value, at, options.working_vertices);
    else if (key == "cluster_above_vertices") readField(value, at, options.cluster_above_vertices);
    else if (key == "clustered_vertices") readField(value, at, options.clustered_vertices);
    else {
      throw Error(where + ": unknown key '" + key +
                  "' (valid: scale_mode, duplicate_distance, min_component_fraction, working_vertices, "
                  "cluster_above_vertices, clustered_vertices)");
    }
  }
}

void applyNonrigidTerm(const json& config, const std::string& where, NonrigidDataTerm& term) {
  requireObject(config, where);
  for (const auto& [key, value] : config.items()) {
    const std::string at = where + "." + key;
    if (key == "weight") readField(value, at, term.weight);
    else if (key == "loss") readField(value, at, term.loss);
    else if (key == "sigma") readField(value, at, term.sigma);
    else throw Error(where + ": unknown key '" + key + "' (valid: weight, loss, sigma)");
  }
}

void applyRefinement(const json& config, const std::string& where, NonrigidOptions& options) {
  requireObject(config, where);
  for (const auto& [key, value] : config.items()) {
    const std::string at = where + "." + key;
    if (key == "rounds") readField(value, at, options.rounds);
    else if (key == "iterations_per_round") readField(value, at, options.iterations_per_round);
    else if (key == "normal_threshold_degrees") readField(value, at, options.normal_threshold_degrees);
    else if (key == "arap_weight") readField(value, at, options.arap_weight);
    else if (key == "laplacian_weight") readField(value, at, options.laplacian_weight);
    else if (key == "edge_weight") readField(value, at, options.edge_weight);
    else if (key == "stiffness_start") readField(value, at, options.stiffness_start);
    else if (key == "scan_to_model") applyNonrigidTerm(value, at, options.scan_to_model);
    else if (key == "model_to_scan") applyNonrigidTerm(value, at, options.model_to_scan);
    else {
      throw Error(where + ": unknown key '" + key +
                  "' (valid: rounds, iterations_per_round, normal_threshold_degrees, arap_weight, laplacian_weight, "
                  "edge_weight, stiffness_start, scan_to_model, model_to_scan)");
    }
  }
}

void applySpectral(const json& config, const std::string& where, SpectralInitialisationOptions& options) {
  requireObject(config, where);
  for (const auto& [key, value] : config.items()) {
    const std::string at = where + "." + key;
    if (key == "descriptor_basis_size") readField(value, at, options.match.descriptor_basis_size);
    else if (key == "initial_size") readField(value, at, options.match.initial_size);
    else if (key == "final_size") readField(value, at, options.match.final_size);
    else if (key == "zoomout_step") readField(value, at, options.match.zoomout_step);
    else if (key == "zoomout_sample_vertices") readField(value, at, options.match.zoomout_sample_vertices);
    else if (key == "orientation_weight") readField(value, at, options.match.functional_map.orientation_weight);
    else if (key == "reliable_score") readField(value, at, options.reliable_score);
    else {
      throw Error(where + ": unknown key '" + key +
                  "' (valid: descriptor_basis_size, initial_size, final_size, zoomout_step, "
                  "zoomout_sample_vertices, orientation_weight, reliable_score)");
    }
  }
}

}  // namespace

const char* const kRegistrationConfigHelp =
    "a JSON object with any of the sections preprocess {scale_mode: auto|area|height|none, duplicate_distance, "
    "min_component_fraction, working_vertices, cluster_above_vertices, clustered_vertices}, spectral {descriptor_basis_size, initial_size, final_size, "
    "zoomout_step, zoomout_sample_vertices, orientation_weight, reliable_score}, correspondence_fit and fit (FitOptions keys, as for 'humanfit fit --config'), "
    "refinement {rounds, iterations_per_round, normal_threshold_degrees, arap_weight, laplacian_weight, edge_weight, "
    "stiffness_start, scan_to_model and model_to_scan: {weight, loss, sigma}}, and the values "
    "max_map_correspondences, hypotheses (true/false), full_fits, retry_fits, limb_search (true/false), refine (true/false), subdivision_levels (0-2), initialisation (spectral|alignment), "
    "partial (auto|partial|whole). "
    "An unknown key is an error.";

void applyRegistrationConfig(const json& config, const std::string& where, RegistrationOptions& options) {
  requireObject(config, where);
  for (const auto& [key, value] : config.items()) {
    const std::string at = where + ": " + key;
    if (key == "preprocess") applyPreprocess(value, at, options.preprocess);
    else if (key == "spectral") applySpectral(value, at, options.spectral);
    else if (key == "correspondence_fit") applyFitConfig(value, at, options.correspondence_fit);
    else if (key == "fit") applyFitConfig(value, at, options.chamfer_fit);
    else if (key == "refinement") applyRefinement(value, at, options.refinement);
    else if (key == "max_map_correspondences") readField(value, at, options.max_map_correspondences);
    else if (key == "refine") readField(value, at, options.refine);
    else if (key == "hypotheses") readField(value, at, options.hypotheses);
    else if (key == "full_fits") readField(value, at, options.full_fits);
    else if (key == "retry_fits") readField(value, at, options.retry_fits);
    else if (key == "limb_search") readField(value, at, options.limb_search);
    else if (key == "subdivision_levels") readField(value, at, options.subdivision_levels);
    else if (key == "initialisation") {
      std::string name;
      readField(value, at, name);
      options.initialisation = parseInitialisation(name);
    } else if (key == "partial") {
      std::string name;
      readField(value, at, name);
      options.partial = parsePartialMode(name);
    } else {
      throw Error(where + ": unknown key '" + key + "'; " + kRegistrationConfigHelp);
    }
  }
}

}  // namespace humanfit::cli
