// The validators of the registration options (one per struct, declared next to it), but for
// validateRegistrationOptions, validateNonrigidOptions and validatePreprocessOptions, which
// sit with their stages.

#include <string>

#include "humanfit/core/error.h"
#include "humanfit/core/internal/option_checks.h"
#include "humanfit/registration/batch.h"
#include "humanfit/registration/extremities.h"
#include "humanfit/registration/partial_scan.h"
#include "humanfit/registration/self_check.h"
#include "humanfit/registration/spectral_initialisation.h"
#include "humanfit/registration/start_hypotheses.h"

namespace humanfit {

using namespace option_checks;

void validateSpectralInitialisationOptions(const SpectralInitialisationOptions& options) {
  validateMatchOptions(options.match);
  requireFinite("SpectralInitialisationOptions", "reliable_score", options.reliable_score);
}

void validateFitScoreOptions(const FitScoreOptions& options) {
  const std::string name = "FitScoreOptions";
  requirePositive(name, "sigma", options.sigma);
  requireAtLeast(name, "max_body_vertices", options.max_body_vertices, 1);
  require(options.max_normal_angle_degrees >= 0 && options.max_normal_angle_degrees <= 180, name,
          "max_normal_angle_degrees", options.max_normal_angle_degrees, "in [0, 180]");
  requireNonNegative(name, "plane_radius", options.plane_radius);
  requireNonNegative(name, "partial_reach", options.partial_reach);
}

void validateHypothesisOptions(const HypothesisOptions& options) {
  const std::string name = "HypothesisOptions";
  if (options.coarse_stages.empty()) throw Error(name + ".coarse_stages is empty");
  for (const FitStageOptions& stage : options.coarse_stages) validateFitStageOptions(stage);
  requireAtLeast(name, "coarse_model_vertices", options.coarse_model_vertices, 0);
  requireAtLeast(name, "alignment_rotations", options.alignment_rotations, 1);
  if (!options.up.allFinite()) throw Error(name + ".up must be finite (zero: unknown)");
  validateFitScoreOptions(options.score);
  requireAtLeast(name, "score_points", options.score_points, 1);
  requireAtLeast(name, "coarse_scan_points", options.coarse_scan_points, 1);
}

void validatePartialDetectionOptions(const PartialDetectionOptions& options) {
  requireFraction("PartialDetectionOptions", "one_sided_normals", options.one_sided_normals);
}

void validateSelfCheckOptions(const SelfCheckOptions& options) {
  const std::string name = "SelfCheckOptions";
  requirePositive(name, "far_distance", options.far_distance);
  requireFraction(name, "suspect_unexplained_scan", options.suspect_unexplained_scan);
  requireFraction(name, "failed_unexplained_scan", options.failed_unexplained_scan);
  requirePositive(name, "deep_distance", options.deep_distance);
  requireFraction(name, "suspect_deep_unexplained_scan", options.suspect_deep_unexplained_scan);
  requireFraction(name, "suspect_unsupported_result", options.suspect_unsupported_result);
  requireFraction(name, "failed_unsupported_result", options.failed_unsupported_result);
  requireFraction(name, "suspect_unsupported_part", options.suspect_unsupported_part);
  requireAtLeast(name, "min_part_vertices", options.min_part_vertices, 0);
  requireNonNegative(name, "penetration_depth", options.penetration_depth);
  requireNonNegative(name, "max_penetration_search", options.max_penetration_search);
  requireAtLeast(name, "min_tree_distance", options.min_tree_distance, 0);
  requireAtLeast(name, "suspect_penetrating_vertices", options.suspect_penetrating_vertices, 0);
  requireNonNegative(name, "partial_reach_distance", options.partial_reach_distance);
  require(options.partial_normal_cosine >= -1 && options.partial_normal_cosine <= 1, name, "partial_normal_cosine",
          options.partial_normal_cosine, "in [-1, 1]");
  requireNonNegative(name, "limit_tolerance", options.limit_tolerance);
  requireAtLeast(name, "suspect_joints_at_limits", options.suspect_joints_at_limits, 0);
  requireNonNegative(name, "suspect_prior_distance", options.suspect_prior_distance);
  requireNonNegative(name, "suspect_shape_distance", options.suspect_shape_distance);
}

void validateBatchOptions(const BatchOptions& options) {
  if (options.jobs < 1) {
    throw Error("batch: the number of parallel jobs must be at least 1, got " + std::to_string(options.jobs));
  }
}

void validateExtremityOptions(const ExtremityOptions& options) {
  requireAtLeast("ExtremityOptions", "graph_neighbors", options.graph_neighbors, 1);
  require(options.max_edge_factor > 0, "ExtremityOptions", "max_edge_factor", options.max_edge_factor,
          "> 0 (infinity keeps every edge)");
}

}  // namespace humanfit
