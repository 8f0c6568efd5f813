// The preview options' validator: defaults pass, each bad field is refused by name, and
// renderPreview refuses them through it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "humanfit/render/preview.h"
#include "test_support/error_message.h"
#include "test_support/option_validation.h"
#include "test_support/unit_square.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;
using namespace testing;  // humanfit::testing: errorMessage, the option checks

TEST(RenderOptionsValidation, Preview) {
  expectDefaultsPassAndEachBadFieldRefused<PreviewOptions>(validatePreviewOptions,
                                                           {{"width", [](auto& o) { o.width = 0; }},
                                                            {"height", [](auto& o) { o.height = -1; }},
                                                            {"red_distance", [](auto& o) { o.red_distance = 0; }},
                                                            {"red_distance", [](auto& o) { o.red_distance = kNan; }}});
}

TEST(RenderOptionsValidation, RenderPreviewRefusesBadOptions) {
  PreviewInput input;
  input.result = testing::unitSquare();
  input.result_distances = Eigen::VectorXd::Zero(4);
  PreviewOptions options;
  options.red_distance = -0.01;
  EXPECT_THAT(errorMessage([&] { renderPreview(input, options); }),
              HasSubstr("PreviewOptions.red_distance must be finite and > 0, got -0.01"));
}

}  // namespace
}  // namespace humanfit
