// The body-model options' validators: defaults pass, each bad field is refused by name, and
// the model builder and the retargeter refuse them through it (before reading anything).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "humanfit/bodymodel/makehuman_model.h"
#include "humanfit/bodymodel/retarget.h"
#include "test_support/error_message.h"
#include "test_support/option_validation.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;
using namespace testing;  // humanfit::testing: errorMessage, the option checks

TEST(BodyModelOptionsValidation, MakeHumanModel) {
  expectDefaultsPassAndEachBadFieldRefused<MakeHumanModelOptions>(
      validateMakeHumanModelOptions, {{"num_shape_components", [](auto& o) { o.num_shape_components = 0; }},
                                      {"population_size", [](auto& o) { o.population_size = o.num_shape_components; }},
                                      {"held_out_size", [](auto& o) { o.held_out_size = 0; }}});
  MakeHumanModelOptions smallest;
  smallest.num_shape_components = 4;
  smallest.population_size = 5;
  smallest.held_out_size = 1;
  EXPECT_EQ(errorMessage([&] { validateMakeHumanModelOptions(smallest); }), "<no humanfit::Error was thrown>");
}

TEST(BodyModelOptionsValidation, Retarget) {
  expectDefaultsPassAndEachBadFieldRefused<RetargetOptions>(
      validateRetargetOptions, {{"shape_components", [](auto& o) { o.shape_components = -1; }},
                                {"shape_weight", [](auto& o) { o.shape_weight = -0.1; }},
                                {"driven_joint_weight", [](auto& o) { o.driven_joint_weight = kNan; }},
                                {"reported_excess", [](auto& o) { o.reported_excess = kInf; }}});
}

TEST(BodyModelOptionsValidation, TheBuilderAndTheRetargeterRefuseBadOptions) {
  MakeHumanModelOptions build;
  build.assets_directory = "/nonexistent/makehuman-assets";
  build.population_size = 3;
  EXPECT_THAT(errorMessage([&] { buildMakeHumanModel(build); }),
              HasSubstr("MakeHumanModelOptions.population_size must be more than num_shape_components (20), got 3"));
  RetargetOptions retarget;
  retarget.shape_weight = -1.0;
  const BodyModel model;
  const BvhMotion motion;
  EXPECT_THAT(errorMessage([&] { BvhRetargeter(model, motion, SkeletonMap(), retarget); }),
              HasSubstr("RetargetOptions.shape_weight must be finite and >= 0, got -1"));
}

}  // namespace
}  // namespace humanfit
