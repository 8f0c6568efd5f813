#include "humanfit/core/statistics.h"

#include <algorithm>
#include <string>
#include <utility>

#include "humanfit/core/error.h"

namespace humanfit {

double quantile(std::vector<double> values, double p) {
  if (values.empty()) throw Error("quantile: no values");
  if (!(p >= 0.0 && p <= 1.0)) throw Error("quantile: p must be in [0, 1], got " + std::to_string(p));
  const std::size_t index = std::min(values.size() - 1, static_cast<std::size_t>(p * values.size()));
  std::nth_element(values.begin(), values.begin() + index, values.end());
  return values[index];
}

double median(std::vector<double> values) { return quantile(std::move(values), 0.5); }

}  // namespace humanfit
