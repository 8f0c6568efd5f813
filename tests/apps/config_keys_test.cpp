// Every key of the fit and register --config files reaches the option field it names, and
// only that field: each key is set to a value unlike its default, then every field of the
// table is read back, so a key that is ignored, or that writes another field, fails here.
// The end-to-end effect of the fields on a fit is tested in fit_cli_test.cpp and in
// tests/fitting.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fit_config.h"
#include "register_config.h"
#include "humanfit/core/error.h"

namespace humanfit::cli {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

// A config key (dotted for a nested object), a value unlike the default, and a reader of
// the field it names. An enumeration's field is read back as a number: `parsed` is then the
// number its name stands for (null: the field reads back as `value`).
template <typename Options>
struct ConfigKey {
  std::string key;
  json value;
  std::function<json(const Options&)> field;
  json parsed = nullptr;

  json expected() const { return parsed.is_null() ? value : parsed; }
};

// {"a.b": v} as {"a": {"b": v}}.
json nestedConfig(const std::string& dotted, const json& value) {
  const size_t dot = dotted.find('.');
  if (dot == std::string::npos) return json{{dotted, value}};
  return json{{dotted.substr(0, dot), nestedConfig(dotted.substr(dot + 1), value)}};
}

json termFields(const DataTermOptions& term) {
  return {term.weight, lossTypeName(term.loss), term.loss_sigma, term.point_to_plane};
}

std::vector<ConfigKey<FitOptions>> fitKeys() {
  std::vector<ConfigKey<FitOptions>> keys = {
      {"num_shape", 4, [](const FitOptions& o) { return json(o.num_shape); }},
      {"fit_scale", true, [](const FitOptions& o) { return json(o.fit_scale); }},
      {"distance_scale", 0.02, [](const FitOptions& o) { return json(o.distance_scale); }},
      {"model_to_scan_max_vertices", 123, [](const FitOptions& o) { return json(o.model_to_scan_max_vertices); }},
      {"normal_threshold_degrees", 45.0, [](const FitOptions& o) { return json(o.normal_threshold_degrees); }},
      {"shape_prior_weight", 0.5, [](const FitOptions& o) { return json(o.shape_prior_weight); }},
      {"pose_prior_weight", 0.25, [](const FitOptions& o) { return json(o.pose_prior_weight); }},
      {"joint_limits_weight", 7.0, [](const FitOptions& o) { return json(o.joint_limits_weight); }},
      {"stiff_joint_prior_weight", 0.125, [](const FitOptions& o) { return json(o.stiff_joint_prior_weight); }},
      {"stiff_joint_prefixes", {"hand_", "foot_"}, [](const FitOptions& o) { return json(o.stiff_joint_prefixes); }},
      {"finger_min_scan_points", 77, [](const FitOptions& o) { return json(o.finger_min_scan_points); }},
      {"finger_max_scan_points", 88, [](const FitOptions& o) { return json(o.finger_max_scan_points); }},
      {"partial", true, [](const FitOptions& o) { return json(o.partial); }},
      {"partial_support_distance", 0.04, [](const FitOptions& o) { return json(o.partial_support_distance); }},
      {"outliers", true, [](const FitOptions& o) { return json(o.outliers); }},
      {"outliers_isolation_k", 13, [](const FitOptions& o) { return json(o.outliers_isolation_k); }},
      {"outliers_isolation_factor", 4.5, [](const FitOptions& o) { return json(o.outliers_isolation_factor); }},
      {"outliers_model_to_scan_factor", 2.5, [](const FitOptions& o) { return json(o.outliers_model_to_scan_factor); }},
      {"outliers_cutoff_factor", 5.5, [](const FitOptions& o) { return json(o.outliers_cutoff_factor); }},
      {"outliers_min_cutoff", 0.3, [](const FitOptions& o) { return json(o.outliers_min_cutoff); }},
      {"alignment_rotations", 5, [](const FitOptions& o) { return json(o.alignment_rotations); }},
      {"alignment_iterations", 9, [](const FitOptions& o) { return json(o.alignment_iterations); }},
      {"alignment_points", 333, [](const FitOptions& o) { return json(o.alignment_points); }},
      {"alignment_trial_points", 444, [](const FitOptions& o) { return json(o.alignment_trial_points); }},
      {"num_threads", 3, [](const FitOptions& o) { return json(o.num_threads); }},
  };
  const std::vector<std::pair<std::string, DataTermOptions FitOptions::*>> terms = {
      {"scan_to_model", &FitOptions::scan_to_model},
      {"model_to_scan", &FitOptions::model_to_scan},
      {"landmarks", &FitOptions::landmarks}};
  for (const auto& [name, term] : terms) {
    const auto part = [term = term](int n) {
      return [term, n](const FitOptions& o) { return termFields(o.*term)[n]; };
    };
    keys.push_back({name + ".weight", 0.75, part(0)});
    keys.push_back({name + ".loss", "geman-mcclure", part(1)});
    keys.push_back({name + ".loss_sigma", 0.03, part(2)});
    keys.push_back({name + ".point_to_plane", !(FitOptions().*term).point_to_plane, part(3)});
  }
  return keys;
}

// The keys of a stage object, set on the list's only entry.
std::vector<ConfigKey<FitStageOptions>> stageKeys() {
  return {
      {"name", "custom", [](const FitStageOptions& s) { return json(s.name); }},
      {"fit_pose", true, [](const FitStageOptions& s) { return json(s.fit_pose); }},
      {"fit_shape", true, [](const FitStageOptions& s) { return json(s.fit_shape); }},
      {"iterations", 17, [](const FitStageOptions& s) { return json(s.iterations); }},
      {"refresh_every", 4, [](const FitStageOptions& s) { return json(s.refresh_every); }},
      {"prior_scale", 8.0, [](const FitStageOptions& s) { return json(s.prior_scale); }},
      {"final_prior_scale", 0.5, [](const FitStageOptions& s) { return json(s.final_prior_scale); }},
      {"max_points", 900, [](const FitStageOptions& s) { return json(s.max_points); }},
      {"fit_fingers", true, [](const FitStageOptions& s) { return json(s.fit_fingers); }},
  };
}

// Sets each key alone, through `apply`, and checks every field of `keys`: the key's own field
// holds the value, every other field its default.
template <typename Options, typename Apply>
void expectEachKeySetsOnlyItsField(const std::vector<ConfigKey<Options>>& keys, const Options& defaults, Apply apply) {
  for (const ConfigKey<Options>& set : keys) {
    ASSERT_NE(set.field(defaults), set.expected()) << set.key << ": the test value must differ from the default";
    const Options options = apply(nestedConfig(set.key, set.value));
    for (const ConfigKey<Options>& read : keys) {
      const json expected = read.key == set.key ? set.expected() : read.field(defaults);
      EXPECT_EQ(read.field(options), expected) << "config key " << set.key << ", field " << read.key;
    }
  }
}

TEST(ConfigKeys, EachFitKeySetsItsFieldAndNoOther) {
  expectEachKeySetsOnlyItsField(fitKeys(), FitOptions(), [](const json& config) {
    FitOptions options;
    applyFitConfig(config, "config.json", options);
    return options;
  });
}

TEST(ConfigKeys, EachStageKeySetsItsFieldAndNoOther) {
  expectEachKeySetsOnlyItsField(stageKeys(), FitStageOptions(), [](const json& stage) {
    FitOptions options;
    applyFitConfig(json{{"stages", json::array({stage})}}, "config.json", options);
    EXPECT_EQ(options.stages.size(), 1u);
    return options.stages.empty() ? FitStageOptions() : options.stages[0];
  });
}

TEST(ConfigKeys, TheHelpAndTheErrorsNameEveryKey) {
  const std::string help = kConfigHelp;
  for (const ConfigKey<FitOptions>& key : fitKeys()) {
    const std::string top = key.key.substr(0, key.key.find('.'));
    EXPECT_THAT(help, HasSubstr(top)) << top;
  }
  for (const ConfigKey<FitStageOptions>& key : stageKeys()) {
    EXPECT_THAT(help, HasSubstr(key.key)) << key.key;
    FitOptions options;
    try {
      applyFitConfig(json{{"stages", json::array({json{{"nmae", "x"}}})}}, "config.json", options);
      ADD_FAILURE() << "a misspelt stage key was accepted";
    } catch (const Error& error) {
      EXPECT_THAT(error.what(), HasSubstr(key.key)) << "the unknown-key message omits " << key.key;
    }
  }
  for (const char* field : {"weight", "loss", "loss_sigma", "point_to_plane"}) {
    EXPECT_THAT(help, HasSubstr(field));
  }
}

std::vector<ConfigKey<RegistrationOptions>> registrationKeys() {
  using R = RegistrationOptions;
  std::vector<ConfigKey<R>> keys = {
      {"preprocess.scale_mode", "height", [](const R& o) { return json(static_cast<int>(o.preprocess.scale_mode)); },
       static_cast<int>(ScaleMode::Height)},
      {"preprocess.duplicate_distance", 0.004, [](const R& o) { return json(o.preprocess.duplicate_distance); }},
      {"preprocess.min_component_fraction", 0.2, [](const R& o) { return json(o.preprocess.min_component_fraction); }},
      {"preprocess.working_vertices", 1234, [](const R& o) { return json(o.preprocess.working_vertices); }},
      {"preprocess.cluster_above_vertices", 4321, [](const R& o) { return json(o.preprocess.cluster_above_vertices); }},
      {"preprocess.clustered_vertices", 2345, [](const R& o) { return json(o.preprocess.clustered_vertices); }},
      {"spectral.descriptor_basis_size", 31, [](const R& o) { return json(o.spectral.match.descriptor_basis_size); }},
      {"spectral.initial_size", 11, [](const R& o) { return json(o.spectral.match.initial_size); }},
      {"spectral.final_size", 66, [](const R& o) { return json(o.spectral.match.final_size); }},
      {"spectral.zoomout_step", 3, [](const R& o) { return json(o.spectral.match.zoomout_step); }},
      {"spectral.zoomout_sample_vertices", 777,
       [](const R& o) { return json(o.spectral.match.zoomout_sample_vertices); }},
      {"spectral.orientation_weight", 0.37,
       [](const R& o) { return json(o.spectral.match.functional_map.orientation_weight); }},
      {"spectral.reliable_score", 0.123, [](const R& o) { return json(o.spectral.reliable_score); }},
      {"correspondence_fit.num_shape", 3, [](const R& o) { return json(o.correspondence_fit.num_shape); }},
      {"fit.num_shape", 5, [](const R& o) { return json(o.chamfer_fit.num_shape); }},
      {"refinement.rounds", 9, [](const R& o) { return json(o.refinement.rounds); }},
      {"refinement.iterations_per_round", 21, [](const R& o) { return json(o.refinement.iterations_per_round); }},
      {"refinement.normal_threshold_degrees", 33.0,
       [](const R& o) { return json(o.refinement.normal_threshold_degrees); }},
      {"refinement.arap_weight", 0.37, [](const R& o) { return json(o.refinement.arap_weight); }},
      {"refinement.laplacian_weight", 0.41, [](const R& o) { return json(o.refinement.laplacian_weight); }},
      {"refinement.edge_weight", 0.43, [](const R& o) { return json(o.refinement.edge_weight); }},
      {"refinement.stiffness_start", 47.0, [](const R& o) { return json(o.refinement.stiffness_start); }},
      {"refinement.scan_to_model.weight", 0.61, [](const R& o) { return json(o.refinement.scan_to_model.weight); }},
      {"refinement.scan_to_model.loss", "welsch",
       [](const R& o) { return json(lossTypeName(o.refinement.scan_to_model.loss)); }},
      {"refinement.scan_to_model.sigma", 0.027, [](const R& o) { return json(o.refinement.scan_to_model.sigma); }},
      {"refinement.model_to_scan.weight", 0.67, [](const R& o) { return json(o.refinement.model_to_scan.weight); }},
      {"refinement.model_to_scan.loss", "tukey",
       [](const R& o) { return json(lossTypeName(o.refinement.model_to_scan.loss)); }},
      {"refinement.model_to_scan.sigma", 0.029, [](const R& o) { return json(o.refinement.model_to_scan.sigma); }},
      {"max_map_correspondences", 555, [](const R& o) { return json(o.max_map_correspondences); }},
      {"refine", !R().refine, [](const R& o) { return json(o.refine); }},
      {"hypotheses", !R().hypotheses, [](const R& o) { return json(o.hypotheses); }},
      {"full_fits", 7, [](const R& o) { return json(o.full_fits); }},
      {"retry_fits", 6, [](const R& o) { return json(o.retry_fits); }},
      {"limb_search", !R().limb_search, [](const R& o) { return json(o.limb_search); }},
      {"subdivision_levels", 2, [](const R& o) { return json(o.subdivision_levels); }},
      {"initialisation", "alignment", [](const R& o) { return json(static_cast<int>(o.initialisation)); },
       static_cast<int>(Initialisation::Alignment)},
      {"partial", "partial", [](const R& o) { return json(static_cast<int>(o.partial)); },
       static_cast<int>(PartialMode::Partial)},
  };
  return keys;
}

TEST(ConfigKeys, EachRegisterKeySetsItsFieldAndNoOther) {
  expectEachKeySetsOnlyItsField(registrationKeys(), RegistrationOptions(), [](const json& config) {
    RegistrationOptions options;
    applyRegistrationConfig(config, "config.json", options);
    return options;
  });
}

TEST(ConfigKeys, TheRegisterHelpNamesEveryKey) {
  const std::string help = kRegistrationConfigHelp;
  for (const ConfigKey<RegistrationOptions>& key : registrationKeys()) {
    // The fit sections' keys are those of the fit command's help (checked above).
    const std::string section = key.key.substr(0, key.key.find('.'));
    const bool fit_section = section == "fit" || section == "correspondence_fit";
    const std::string name = fit_section ? section : key.key.substr(key.key.rfind('.') + 1);
    EXPECT_THAT(help, HasSubstr(name)) << key.key;
  }
}

}  // namespace
}  // namespace humanfit::cli
