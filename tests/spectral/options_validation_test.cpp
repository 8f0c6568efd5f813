// The validators of the spectral options: defaults pass, each bad field is refused by name,
// and the functions that take the options refuse them through the validators.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "humanfit/spectral/cotangent_laplacian.h"
#include "humanfit/spectral/descriptors.h"
#include "humanfit/spectral/eigenpairs.h"
#include "humanfit/spectral/functional_map.h"
#include "humanfit/spectral/heat_geodesics.h"
#include "humanfit/spectral/point_cloud_laplacian.h"
#include "humanfit/spectral/shape_matching.h"
#include "humanfit/spectral/spectral_shape.h"
#include "humanfit/spectral/zoomout.h"
#include "test_support/error_message.h"
#include "test_support/option_validation.h"
#include "test_support/unit_square.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;
using namespace testing;  // humanfit::testing: errorMessage, the option checks

TEST(SpectralOptionsValidation, Eigenpairs) {
  expectDefaultsPassAndEachBadFieldRefused<EigenpairOptions>(
      validateEigenpairOptions, {{"count", [](auto& o) { o.count = 0; }},
                                 {"relative_shift", [](auto& o) { o.relative_shift = 0; }},
                                 {"relative_shift", [](auto& o) { o.relative_shift = kNan; }},
                                 {"slice_size", [](auto& o) { o.slice_size = -1; }},
                                 {"subspace_size", [](auto& o) { o.subspace_size = -5; }},
                                 {"max_iterations", [](auto& o) { o.max_iterations = 0; }},
                                 {"tolerance", [](auto& o) { o.tolerance = -1e-12; }},
                                 {"tolerance", [](auto& o) { o.tolerance = kInf; }}});
}

TEST(SpectralOptionsValidation, ZoomOut) {
  expectDefaultsPassAndEachBadFieldRefused<ZoomOutOptions>(
      validateZoomOutOptions, {{"final_size", [](auto& o) { o.final_size = 0; }},
                               {"step", [](auto& o) { o.step = 0; }},
                               {"sample_vertices", [](auto& o) { o.sample_vertices = -1; }}});
}

TEST(SpectralOptionsValidation, Descriptors) {
  expectDefaultsPassAndEachBadFieldRefused<DescriptorOptions>(
      validateDescriptorOptions, {{"num_scales", [](auto& o) { o.num_scales = 0; }},
                                  {"variance_factor", [](auto& o) { o.variance_factor = 0; }},
                                  {"variance_factor", [](auto& o) { o.variance_factor = kNan; }}});
}

TEST(SpectralOptionsValidation, FunctionalMap) {
  expectDefaultsPassAndEachBadFieldRefused<FunctionalMapOptions>(
      validateFunctionalMapOptions,
      {{"descriptor_weight", [](auto& o) { o.descriptor_weight = -1; }},
       {"laplacian_commutativity_weight", [](auto& o) { o.laplacian_commutativity_weight = kNan; }},
       {"descriptor_commutativity_weight", [](auto& o) { o.descriptor_commutativity_weight = kInf; }},
       {"orientation_weight", [](auto& o) { o.orientation_weight = -0.1; }}});
}

TEST(SpectralOptionsValidation, HeatGeodesics) {
  expectDefaultsPassAndEachBadFieldRefused<HeatGeodesicOptions>(
      validateHeatGeodesicOptions, {{"time_factor", [](auto& o) { o.time_factor = 0; }},
                                    {"time_factor", [](auto& o) { o.time_factor = kInf; }},
                                    {"minimum_face_quality", [](auto& o) { o.minimum_face_quality = kNan; }},
                                    {"minimum_face_quality", [](auto& o) { o.minimum_face_quality = 1.5; }}});
}

TEST(SpectralOptionsValidation, LaplacianAndSpectralShape) {
  expectDefaultsPassAndEachBadFieldRefused<LaplacianOptions>(
      validateLaplacianOptions, {{"minimum_face_quality", [](auto& o) { o.minimum_face_quality = -0.1; }}});
  expectDefaultsPassAndEachBadFieldRefused<SpectralShapeOptions>(
      validateSpectralShapeOptions,
      {{"minimum_face_quality", [](auto& o) { o.laplacian.minimum_face_quality = kNan; }}});
}

TEST(SpectralOptionsValidation, PointCloudLaplacian) {
  expectDefaultsPassAndEachBadFieldRefused<PointCloudLaplacianOptions>(
      validatePointCloudLaplacianOptions, {{"neighbors", [](auto& o) { o.neighbors = 3; }},
                                           {"neighbors", [](auto& o) { o.neighbors = 257; }},
                                           {"minimum_face_quality", [](auto& o) { o.minimum_face_quality = 1; }}});
}

TEST(SpectralOptionsValidation, MatchCoversTheNestedOptions) {
  expectDefaultsPassAndEachBadFieldRefused<MatchOptions>(
      validateMatchOptions, {{"initial_size", [](auto& o) { o.initial_size = 1; }},
                             {"final_size", [](auto& o) { o.final_size = o.initial_size - 1; }},
                             {"descriptor_basis_size", [](auto& o) { o.descriptor_basis_size = 1; }},
                             {"descriptor_subsample", [](auto& o) { o.descriptor_subsample = 0; }},
                             {"zoomout_step", [](auto& o) { o.zoomout_step = 0; }},
                             {"zoomout_sample_vertices", [](auto& o) { o.zoomout_sample_vertices = -1; }},
                             {"num_scales", [](auto& o) { o.descriptors.num_scales = 0; }},
                             {"descriptor_weight", [](auto& o) { o.functional_map.descriptor_weight = -1; }},
                             {"tolerance", [](auto& o) { o.eigenpairs.tolerance = 0; }}});
}

TEST(SpectralOptionsValidation, MatchIgnoresTheEigenpairCountItSetsItself) {
  MatchOptions options;
  options.eigenpairs.count = 0;
  EXPECT_NO_THROW(validateMatchOptions(options));
}

TEST(SpectralOptionsValidation, TheConsumingFunctionsRefuseBadOptions) {
  LaplacianOptions laplacian;
  laplacian.minimum_face_quality = kNan;
  EXPECT_THAT(errorMessage([&] { cotangentLaplacian(testing::unitSquare(), laplacian); }),
              HasSubstr("LaplacianOptions.minimum_face_quality"));
  SpectralShape source(testing::unitSquare()), target(testing::unitSquare());
  MatchOptions match;
  match.functional_map.descriptor_weight = -1;
  EXPECT_THAT(errorMessage([&] { matchShapes(source, target, {}, match); }),
              HasSubstr("FunctionalMapOptions.descriptor_weight must be finite and >= 0, got -1"));
}

}  // namespace
}  // namespace humanfit
