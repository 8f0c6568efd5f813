// The validators of the fitting options: defaults pass, each bad field is refused by name,
// and the functions that take the options refuse them through the validators.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "humanfit/fitting/fitter.h"
#include "humanfit/fitting/initial_alignment.h"
#include "humanfit/fitting/irls.h"
#include "humanfit/fitting/lms_plane_fit.h"
#include "humanfit/fitting/normal_estimation.h"
#include "humanfit/fitting/normal_orientation.h"
#include "humanfit/fitting/pose_corpus.h"
#include "humanfit/fitting/random_body.h"
#include "test_support/error_message.h"
#include "test_support/option_validation.h"
#include "test_support/random_body_model.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;
using namespace testing;  // humanfit::testing: errorMessage, the option checks

TEST(FittingOptionsValidation, DataTermAndStage) {
  expectDefaultsPassAndEachBadFieldRefused<DataTermOptions>(validateDataTermOptions,
                                                            {{"weight", [](auto& o) { o.weight = -1; }},
                                                             {"weight", [](auto& o) { o.weight = kInf; }},
                                                             {"loss_sigma", [](auto& o) { o.loss_sigma = 0; }}});
  expectDefaultsPassAndEachBadFieldRefused<FitStageOptions>(
      validateFitStageOptions, {{"iterations", [](auto& o) { o.iterations = 0; }},
                                {"refresh_every", [](auto& o) { o.refresh_every = 0; }},
                                {"got 10, 5 and -1", [](auto& o) { o.max_points = -1; }},
                                {"final_prior_scale > 0, got 1 and nan", [](auto& o) { o.final_prior_scale = kNan; }},
                                {"prior_scale", [](auto& o) { o.prior_scale = 0; }}});
}

TEST(FittingOptionsValidation, FitOptionsCoverTheirTermsAndStages) {
  const BodyModel model = testing::randomModel({-1, 0, 1}, 50, 10);  // FitOptions::num_shape 10 fits
  expectDefaultsPassAndEachBadFieldRefused<FitOptions>(
      [&](const FitOptions& options) { validateFitOptions(options, model); },
      {{"num_shape", [](auto& o) { o.num_shape = 50; }},
       {"model_to_scan: DataTermOptions.weight", [](auto& o) { o.model_to_scan.weight = -1; }},
       {"landmarks: DataTermOptions.loss_sigma", [](auto& o) { o.landmarks.loss_sigma = kNan; }},
       {"stage 'coarse' needs iterations >= 1, refresh_every >= 1",
        [](auto& o) {
          o.stages.front().name = "coarse";
          o.stages.front().refresh_every = 0;
        }},
       {"normal_threshold_degrees", [](auto& o) { o.normal_threshold_degrees = 190; }},
       {"outliers_model_to_scan_factor", [](auto& o) { o.outliers_model_to_scan_factor = -1; }}});
}

TEST(FittingOptionsValidation, InitialAlignment) {
  expectDefaultsPassAndEachBadFieldRefused<InitialAlignmentOptions>(
      validateInitialAlignmentOptions, {{"num_rotations", [](auto& o) { o.num_rotations = 0; }},
                                        {"icp_iterations", [](auto& o) { o.icp_iterations = 0; }},
                                        {"max_points", [](auto& o) { o.max_points = 2; }},
                                        {"up", [](auto& o) { o.up.x() = kNan; }},
                                        {"min_up_cosine", [](auto& o) { o.min_up_cosine = 1.5; }},
                                        {"outliers_cutoff_factor",
                                         [](auto& o) {
                                           o.outliers = true;
                                           o.outliers_cutoff_factor = 0;
                                         }},
                                        {"outliers_min_cutoff", [](auto& o) {
                                           o.outliers = true;
                                           o.outliers_min_cutoff = -1;
                                         }}});
  InitialAlignmentOptions unused_outlier_options;
  unused_outlier_options.outliers_cutoff_factor = 0;  // outliers is false: not used
  EXPECT_NO_THROW(validateInitialAlignmentOptions(unused_outlier_options));
}

TEST(FittingOptionsValidation, IrlsRandomBodyCorpusLms) {
  expectDefaultsPassAndEachBadFieldRefused<IrlsOptions>(validateIrlsOptions,
                                                        {{"sigma", [](auto& o) { o.sigma = -1; }},
                                                         {"max_iterations", [](auto& o) { o.max_iterations = -1; }},
                                                         {"tolerance", [](auto& o) { o.tolerance = kNan; }}});
  expectDefaultsPassAndEachBadFieldRefused<RandomBodyOptions>(
      validateRandomBodyOptions, {{"num_shape", [](auto& o) { o.num_shape = -1; }},
                                  {"shape_standard_deviation", [](auto& o) { o.shape_standard_deviation = -1; }},
                                  {"shape_clip", [](auto& o) { o.shape_clip = kInf; }},
                                  {"pose_scale", [](auto& o) { o.pose_scale = kNan; }},
                                  {"finger_standard_deviation", [](auto& o) { o.finger_standard_deviation = -1; }}});
  expectDefaultsPassAndEachBadFieldRefused<CorpusOptions>(validateCorpusOptions,
                                                          {{"kinds", [](auto& o) { o.kinds.clear(); }},
                                                           {"scan_points", [](auto& o) { o.scan_points = 99; }},
                                                           {"noise_mm", [](auto& o) { o.noise_mm = -1; }}});
  expectDefaultsPassAndEachBadFieldRefused<LmsPlaneOptions>(
      validateLmsPlaneOptions, {{"num_samples", [](auto& o) { o.num_samples = 0; }},
                                {"inlier_threshold", [](auto& o) { o.inlier_threshold = 0; }},
                                {"noise_scale", [](auto& o) { o.noise_scale = -1; }},
                                {"noise_floor", [](auto& o) { o.noise_floor = kNan; }},
                                {"max_regions", [](auto& o) { o.max_regions = 0; }}});
}

TEST(FittingOptionsValidation, Normals) {
  expectDefaultsPassAndEachBadFieldRefused<NormalOrientationOptions>(
      validateNormalOrientationOptions,
      {{"k", [](auto& o) { o.k = 0; }}, {"one_sided_mean", [](auto& o) { o.one_sided_mean = kNan; }}});
  NormalOrientationOptions keep;
  keep.method = OrientationMethod::Keep;
  keep.k = 0;  // unused by this method
  EXPECT_NO_THROW(validateNormalOrientationOptions(keep));
  expectDefaultsPassAndEachBadFieldRefused<NormalEstimationOptions>(
      validateNormalEstimationOptions, {{"k", [](auto& o) { o.k = 2; }},
                                        {"radius", [](auto& o) { o.radius = -1; }},
                                        {"localization_scale", [](auto& o) { o.localization_scale = kInf; }},
                                        {"noise_scale", [](auto& o) { o.noise_scale = kNan; }},
                                        {"robust_iterations", [](auto& o) { o.robust_iterations = -1; }},
                                        {"consensus_passes", [](auto& o) { o.consensus_passes = -1; }},
                                        {"consensus_threshold", [](auto& o) { o.consensus_threshold = 0; }},
                                        {"lms_samples", [](auto& o) { o.lms_samples = 0; }},
                                        {"inlier_threshold", [](auto& o) { o.inlier_threshold = kNan; }},
                                        {"num_threads", [](auto& o) { o.num_threads = -1; }}});
}

TEST(FittingOptionsValidation, TheConsumingFunctionsRefuseBadOptions) {
  IrlsOptions irls;
  irls.tolerance = -1;
  EXPECT_THAT(errorMessage([&] { fitLineIrls(Eigen::Vector3d(0, 1, 2), Eigen::Vector3d(1, 2, 3), irls); }),
              HasSubstr("IrlsOptions.tolerance must be finite and >= 0, got -1"));
  NormalEstimationOptions normals;
  normals.lms_samples = 0;
  EXPECT_THAT(errorMessage([&] { estimateNormals(Points::Random(30, 3), normals); }),
              HasSubstr("NormalEstimationOptions.lms_samples must be at least 1, got 0"));
}

}  // namespace
}  // namespace humanfit
