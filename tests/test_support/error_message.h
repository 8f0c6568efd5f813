#pragma once
// The message of the humanfit::Error an action throws, for EXPECT_THAT(..., HasSubstr(...)).

#include <functional>
#include <string>

#include "humanfit/core/error.h"

namespace humanfit::testing {

// The what() of the humanfit::Error that `action` throws, or a note that it threw none
// (which no HasSubstr expectation of an error message matches).
inline std::string errorMessage(const std::function<void()>& action) {
  try {
    action();
  } catch (const Error& error) {
    return error.what();
  }
  return "<no humanfit::Error was thrown>";
}

}  // namespace humanfit::testing
