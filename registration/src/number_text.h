#pragma once
// Numbers as the registration's messages and stage details show them.
#include <iomanip>
#include <sstream>
#include <string>

namespace humanfit {

// `value` with exactly `decimals` digits after the point ("0.42").
inline std::string fixed(double value, int decimals) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(decimals) << value;
  return out.str();
}

// A fraction as a percentage with one decimal ("12.3%").
inline std::string percent(double fraction) { return fixed(100.0 * fraction, 1) + "%"; }

}  // namespace humanfit
