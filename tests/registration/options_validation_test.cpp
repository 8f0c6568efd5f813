// The validators of the registration options: defaults pass, each bad field is refused by
// name, validateRegistrationOptions covers the nested options, and the functions that take
// the options refuse them through the validators.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "humanfit/registration/batch.h"
#include "humanfit/registration/extremities.h"
#include "humanfit/registration/partial_scan.h"
#include "humanfit/registration/registration.h"
#include "humanfit/registration/registration_outputs.h"
#include "humanfit/registration/self_check.h"
#include "humanfit/registration/spectral_initialisation.h"
#include "humanfit/registration/start_hypotheses.h"
#include "test_support/error_message.h"
#include "test_support/option_validation.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;
using namespace testing;  // humanfit::testing: errorMessage, the option checks

TEST(RegistrationOptionsValidation, SpectralInitialisation) {
  expectDefaultsPassAndEachBadFieldRefused<SpectralInitialisationOptions>(
      validateSpectralInitialisationOptions, {{"reliable_score", [](auto& o) { o.reliable_score = kNan; }},
                                              {"zoomout_step", [](auto& o) { o.match.zoomout_step = 0; }}});
}

TEST(RegistrationOptionsValidation, FitScoreAndHypotheses) {
  expectDefaultsPassAndEachBadFieldRefused<FitScoreOptions>(
      validateFitScoreOptions, {{"sigma", [](auto& o) { o.sigma = 0; }},
                                {"max_body_vertices", [](auto& o) { o.max_body_vertices = 0; }},
                                {"max_normal_angle_degrees", [](auto& o) { o.max_normal_angle_degrees = 200; }},
                                {"plane_radius", [](auto& o) { o.plane_radius = -1; }},
                                {"partial_reach", [](auto& o) { o.partial_reach = kInf; }}});
  expectDefaultsPassAndEachBadFieldRefused<HypothesisOptions>(
      validateHypothesisOptions, {{"coarse_stages", [](auto& o) { o.coarse_stages.clear(); }},
                                  {"needs iterations >= 1", [](auto& o) { o.coarse_stages[0].iterations = 0; }},
                                  {"coarse_model_vertices", [](auto& o) { o.coarse_model_vertices = -1; }},
                                  {"alignment_rotations", [](auto& o) { o.alignment_rotations = 0; }},
                                  {"up", [](auto& o) { o.up.y() = kInf; }},
                                  {"FitScoreOptions.sigma", [](auto& o) { o.score.sigma = kNan; }},
                                  {"score_points", [](auto& o) { o.score_points = 0; }},
                                  {"coarse_scan_points", [](auto& o) { o.coarse_scan_points = 0; }}});
}

TEST(RegistrationOptionsValidation, PartialDetectionBatchExtremities) {
  expectDefaultsPassAndEachBadFieldRefused<PartialDetectionOptions>(
      validatePartialDetectionOptions, {{"one_sided_normals", [](auto& o) { o.one_sided_normals = -0.5; }}});
  expectDefaultsPassAndEachBadFieldRefused<BatchOptions>(validateBatchOptions, {{"jobs", [](auto& o) { o.jobs = 0; }}});
  expectDefaultsPassAndEachBadFieldRefused<ExtremityOptions>(
      validateExtremityOptions, {{"graph_neighbors", [](auto& o) { o.graph_neighbors = 0; }},
                                 {"max_edge_factor", [](auto& o) { o.max_edge_factor = 0; }}});
  ExtremityOptions keep_every_edge;
  keep_every_edge.max_edge_factor = kInf;
  EXPECT_NO_THROW(validateExtremityOptions(keep_every_edge));
}

TEST(RegistrationOptionsValidation, Outputs) {
  expectDefaultsPassAndEachBadFieldRefused<RegistrationOutputOptions>(
      validateRegistrationOutputOptions, {{"PreviewOptions.width", [](auto& o) { o.preview_options.width = 0; }}});
  RegistrationOutputOptions no_preview;
  no_preview.preview = false;
  no_preview.preview_options.width = 0;  // not drawn
  EXPECT_NO_THROW(validateRegistrationOutputOptions(no_preview));
}

TEST(RegistrationOptionsValidation, SelfCheck) {
  expectDefaultsPassAndEachBadFieldRefused<SelfCheckOptions>(
      validateSelfCheckOptions,
      {{"far_distance", [](auto& o) { o.far_distance = 0; }},
       {"suspect_unexplained_scan", [](auto& o) { o.suspect_unexplained_scan = 1.5; }},
       {"failed_unexplained_scan", [](auto& o) { o.failed_unexplained_scan = -0.1; }},
       {"deep_distance", [](auto& o) { o.deep_distance = 0.0; }},
       {"suspect_deep_unexplained_scan", [](auto& o) { o.suspect_deep_unexplained_scan = 2.0; }},
       {"suspect_unsupported_result", [](auto& o) { o.suspect_unsupported_result = kNan; }},
       {"failed_unsupported_result", [](auto& o) { o.failed_unsupported_result = 2; }},
       {"suspect_unsupported_part", [](auto& o) { o.suspect_unsupported_part = -1; }},
       {"min_part_vertices", [](auto& o) { o.min_part_vertices = -1; }},
       {"penetration_depth", [](auto& o) { o.penetration_depth = -1; }},
       {"max_penetration_search", [](auto& o) { o.max_penetration_search = kNan; }},
       {"min_tree_distance", [](auto& o) { o.min_tree_distance = -1; }},
       {"suspect_penetrating_vertices", [](auto& o) { o.suspect_penetrating_vertices = -1; }},
       {"partial_reach_distance", [](auto& o) { o.partial_reach_distance = kInf; }},
       {"partial_normal_cosine", [](auto& o) { o.partial_normal_cosine = 1.5; }},
       {"limit_tolerance", [](auto& o) { o.limit_tolerance = -1; }},
       {"suspect_joints_at_limits", [](auto& o) { o.suspect_joints_at_limits = -1; }},
       {"suspect_prior_distance", [](auto& o) { o.suspect_prior_distance = kNan; }},
       {"suspect_shape_distance", [](auto& o) { o.suspect_shape_distance = -1.0; }}});
}

TEST(RegistrationOptionsValidation, RegistrationCoversTheNestedOptions) {
  expectDefaultsPassAndEachBadFieldRefused<RegistrationOptions>(
      validateRegistrationOptions,
      {{"subdivision_levels", [](auto& o) { o.subdivision_levels = 3; }},
       {"max_map_correspondences", [](auto& o) { o.max_map_correspondences = 0; }},
       {"full_fit_margin", [](auto& o) { o.full_fit_margin = -1; }},
       {"num_threads", [](auto& o) { o.num_threads = 0; }},
       {"working_vertices", [](auto& o) { o.preprocess.working_vertices = 5; }},
       {"one_sided_normals", [](auto& o) { o.partial_detection.one_sided_normals = 2; }},
       {"graph_neighbors", [](auto& o) { o.extremities.graph_neighbors = 0; }},
       {"EigenpairOptions.tolerance", [](auto& o) { o.spectral.match.eigenpairs.tolerance = 0; }},
       {"HypothesisOptions.score_points", [](auto& o) { o.hypothesis.score_points = 0; }},
       {"rounds", [](auto& o) { o.refinement.rounds = 0; }},
       {"far_distance", [](auto& o) { o.self_check.far_distance = kNan; }}});
}

TEST(RegistrationOptionsValidation, RegistrationSkipsTheOptionsOfStagesItDoesNotRun) {
  RegistrationOptions options;
  options.refine = false;
  options.refinement.rounds = 0;
  options.hypotheses = false;
  options.hypothesis.score_points = 0;
  options.initialisation = Initialisation::Alignment;
  options.spectral.match.zoomout_step = 0;
  options.extremities.graph_neighbors = 0;
  options.refinement.num_threads = 0;  // the registration's num_threads replaces it
  EXPECT_NO_THROW(validateRegistrationOptions(options));
  options.refine = true;
  options.refinement.rounds = 8;
  EXPECT_NO_THROW(validateRegistrationOptions(options));
}

TEST(RegistrationOptionsValidation, TheConsumingFunctionsRefuseBadOptions) {
  SelfCheckOptions self_check;
  self_check.partial_normal_cosine = kNan;
  EXPECT_THAT(errorMessage([&] { partialAfterFit(SelfCheck{}, self_check, 0.0); }),
              HasSubstr("SelfCheckOptions.partial_normal_cosine must be in [-1, 1], got nan"));
  BatchOptions batch;
  batch.jobs = 0;
  EXPECT_THAT(errorMessage([&] {
                runBatch(
                    {}, [](const BatchItem&) { return BatchFields{}; }, {}, batch);
              }),
              HasSubstr("the number of parallel jobs must be at least 1, got 0"));
}

}  // namespace
}  // namespace humanfit
