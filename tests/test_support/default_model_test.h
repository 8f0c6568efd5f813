#pragma once
// Tests that need the default model the build makes from the MakeHuman assets
// (HUMANFIT_TEST_DEFAULT_MODEL) skip, saying so, when it is absent (a build configured with
// -DHUMANFIT_BUILD_DEFAULT_MODEL=OFF and no model put in its place): they derive their
// fixture from DefaultModelTest, or start their SetUp or body with
// HUMANFIT_SKIP_WITHOUT_DEFAULT_MODEL().
//
// Such a test run as a quick unit test (CTest label unit, which sets HUMANFIT_TEST_UNIT)
// fails instead: it belongs among the end-to-end tests listed in tests/CMakeLists.txt.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

namespace humanfit::testing {

inline bool haveDefaultModel() { return std::filesystem::exists(HUMANFIT_TEST_DEFAULT_MODEL); }

#define HUMANFIT_SKIP_WITHOUT_DEFAULT_MODEL()                                                        \
  do {                                                                                               \
    if (std::getenv("HUMANFIT_TEST_UNIT") != nullptr) {                                              \
      FAIL() << "this test needs the default model, so it is no quick unit test: list it among the " \
                "end-to-end tests of its folder in tests/CMakeLists.txt";                            \
    }                                                                                                \
    if (!::humanfit::testing::haveDefaultModel()) {                                                  \
      GTEST_SKIP() << "needs the default model, which is absent: " << HUMANFIT_TEST_DEFAULT_MODEL    \
                   << " (build the target default_model)";                                           \
    }                                                                                                \
  } while (false)

class DefaultModelTest : public ::testing::Test {
 protected:
  void SetUp() override { HUMANFIT_SKIP_WITHOUT_DEFAULT_MODEL(); }
};

}  // namespace humanfit::testing
