#pragma once
// Checks of a validateXOptions function: the default options pass, and each spoiled field
// is refused with a humanfit::Error whose message names that field.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "test_support/error_message.h"

namespace humanfit::testing {

// Values no finite-number check lets through.
inline constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();

// One invalid value: the field the message must name and how to spoil the options with it.
template <typename Options>
struct BadField {
  std::string field;
  std::function<void(Options&)> spoil;
};

// validate(Options{}) throws nothing; validate(spoiled) throws naming the field, for each case.
template <typename Options>
void expectDefaultsPassAndEachBadFieldRefused(const std::function<void(const Options&)>& validate,
                                              const std::vector<BadField<Options>>& cases) {
  EXPECT_EQ(errorMessage([&] { validate(Options{}); }), "<no humanfit::Error was thrown>");
  for (const BadField<Options>& bad : cases) {
    Options options;
    bad.spoil(options);
    EXPECT_THAT(errorMessage([&] { validate(options); }), ::testing::HasSubstr(bad.field)) << "field " << bad.field;
  }
}

}  // namespace humanfit::testing
