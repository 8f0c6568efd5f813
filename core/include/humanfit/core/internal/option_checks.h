#pragma once
// Internal: the field checks of the validateXOptions functions, not part of humanfit's API
// (docs/library.md).
//
// Each check throws humanfit::Error "<Struct>.<field> must be <requirement>, got <value>"
// when the field is out of its range, for example "EigenpairOptions.count must be at least
// 1, got 0". `options` names the struct ("EigenpairOptions"), `field` the member.

#include <cmath>
#include <sstream>
#include <string>

#include "humanfit/core/error.h"

namespace humanfit::option_checks {

// The value as an error message shows it: integers exactly, doubles with 6 significant
// digits, "nan" and "inf" as such.
template <typename T>
std::string shown(T value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// Throws "<options>.<field> must be <requirement>, got <value>" unless ok.
template <typename T>
void require(bool ok, const std::string& options, const std::string& field, T value, const std::string& requirement) {
  if (!ok) throw Error(options + "." + field + " must be " + requirement + ", got " + shown(value));
}

// An integer count or size at least `minimum`.
inline void requireAtLeast(const std::string& options, const std::string& field, long long value, long long minimum) {
  require(value >= minimum, options, field, value, "at least " + std::to_string(minimum));
}

// A finite number >= 0 (a weight, a distance that may be zero, a noise level).
inline void requireNonNegative(const std::string& options, const std::string& field, double value) {
  require(std::isfinite(value) && value >= 0.0, options, field, value, "finite and >= 0");
}

// A finite number > 0 (a scale, a tolerance, a distance that must not be zero).
inline void requirePositive(const std::string& options, const std::string& field, double value) {
  require(std::isfinite(value) && value > 0.0, options, field, value, "finite and > 0");
}

// A finite number of any sign.
inline void requireFinite(const std::string& options, const std::string& field, double value) {
  require(std::isfinite(value), options, field, value, "finite");
}

// A fraction in [0, 1].
inline void requireFraction(const std::string& options, const std::string& field, double value) {
  require(value >= 0.0 && value <= 1.0, options, field, value, "in [0, 1]");
}

}  // namespace humanfit::option_checks
