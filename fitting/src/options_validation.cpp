// The validators of the fitting options (one per struct, declared next to it), but for
// validateFitOptions and validateVirtualScanOptions, which sit with their fitter and scanner.

#include <cmath>
#include <string>

#include "humanfit/core/error.h"
#include "humanfit/core/internal/option_checks.h"
#include "humanfit/fitting/fitter.h"
#include "humanfit/fitting/initial_alignment.h"
#include "humanfit/fitting/irls.h"
#include "humanfit/fitting/lms_plane_fit.h"
#include "humanfit/fitting/normal_estimation.h"
#include "humanfit/fitting/normal_orientation.h"
#include "humanfit/fitting/pose_corpus.h"
#include "humanfit/fitting/random_body.h"

namespace humanfit {

using namespace option_checks;

void validateDataTermOptions(const DataTermOptions& options) {
  requireNonNegative("DataTermOptions", "weight", options.weight);
  if (!(options.loss_sigma > 0.0) || !std::isfinite(options.loss_sigma)) {
    throw Error("DataTermOptions.loss_sigma: the noise scale sigma must be positive and finite, got " +
                shown(options.loss_sigma));
  }
}

void validateFitStageOptions(const FitStageOptions& options) {
  const std::string stage = "FitStageOptions: stage '" + options.name + "'";
  if (options.iterations < 1 || options.refresh_every < 1 || options.max_points < 0) {
    throw Error(stage + " needs iterations >= 1, refresh_every >= 1 and max_points >= 0 (0: every point), got " +
                shown(options.iterations) + ", " + shown(options.refresh_every) + " and " + shown(options.max_points));
  }
  for (double scale : {options.prior_scale, options.final_prior_scale}) {
    if (!(scale > 0.0) || !std::isfinite(scale)) {
      throw Error(stage + " needs finite prior_scale and final_prior_scale > 0, got " + shown(options.prior_scale) +
                  " and " + shown(options.final_prior_scale));
    }
  }
}

void validateInitialAlignmentOptions(const InitialAlignmentOptions& options) {
  const std::string name = "InitialAlignmentOptions";
  requireAtLeast(name, "num_rotations", options.num_rotations, 1);
  requireAtLeast(name, "icp_iterations", options.icp_iterations, 1);
  requireAtLeast(name, "max_points", options.max_points, 3);
  if (!options.up.allFinite()) throw Error(name + ".up must be finite (zero: unknown)");
  require(options.min_up_cosine >= -1.0 && options.min_up_cosine <= 1.0, name, "min_up_cosine", options.min_up_cosine,
          "in [-1, 1]");
  if (options.outliers) {
    requirePositive(name, "outliers_cutoff_factor", options.outliers_cutoff_factor);
    requireNonNegative(name, "outliers_min_cutoff", options.outliers_min_cutoff);
  }
}

void validateIrlsOptions(const IrlsOptions& options) {
  requireNonNegative("IrlsOptions", "sigma", options.sigma);
  requireAtLeast("IrlsOptions", "max_iterations", options.max_iterations, 0);
  requireNonNegative("IrlsOptions", "tolerance", options.tolerance);
}

void validateRandomBodyOptions(const RandomBodyOptions& options) {
  const std::string name = "RandomBodyOptions";
  requireAtLeast(name, "num_shape", options.num_shape, 0);
  requireNonNegative(name, "shape_standard_deviation", options.shape_standard_deviation);
  requireNonNegative(name, "shape_clip", options.shape_clip);
  requireNonNegative(name, "pose_scale", options.pose_scale);
  requireNonNegative(name, "finger_standard_deviation", options.finger_standard_deviation);
}

void validateCorpusOptions(const CorpusOptions& options) {
  if (options.kinds.empty()) throw Error("CorpusOptions.kinds is empty");
  requireAtLeast("CorpusOptions", "scan_points", options.scan_points, 100);
  requireNonNegative("CorpusOptions", "noise_mm", options.noise_mm);
}

void validateLmsPlaneOptions(const LmsPlaneOptions& options) {
  const std::string name = "LmsPlaneOptions";
  requireAtLeast(name, "num_samples", options.num_samples, 1);
  requirePositive(name, "inlier_threshold", options.inlier_threshold);
  requireNonNegative(name, "noise_scale", options.noise_scale);
  requireNonNegative(name, "noise_floor", options.noise_floor);
  requireAtLeast(name, "max_regions", options.max_regions, 1);
}

void validateNormalOrientationOptions(const NormalOrientationOptions& options) {
  if (options.method == OrientationMethod::MinimumSpanningTree) {
    requireAtLeast("NormalOrientationOptions", "k", options.k, 1);
    requireFraction("NormalOrientationOptions", "one_sided_mean", options.one_sided_mean);
  }
}

void validateNormalEstimationOptions(const NormalEstimationOptions& options) {
  const std::string name = "NormalEstimationOptions";
  requireAtLeast(name, "k", options.k, 3);
  requireNonNegative(name, "radius", options.radius);
  requireNonNegative(name, "localization_scale", options.localization_scale);
  requireNonNegative(name, "noise_scale", options.noise_scale);
  requireAtLeast(name, "robust_iterations", options.robust_iterations, 0);
  if (options.consensus_passes < 0 || !(options.consensus_threshold > 0.0) ||
      !std::isfinite(options.consensus_threshold)) {
    throw Error(name + ": consensus_passes must be >= 0 and consensus_threshold positive and finite, got " +
                shown(options.consensus_passes) + " and " + shown(options.consensus_threshold));
  }
  requireAtLeast(name, "lms_samples", options.lms_samples, 1);
  requirePositive(name, "inlier_threshold", options.inlier_threshold);
  require(options.num_threads >= 0, name, "num_threads", options.num_threads, ">= 0 (0: every core)");
}

}  // namespace humanfit
