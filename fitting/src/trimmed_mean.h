#pragma once
// Shared by the initial alignment and the fitter's front/back trial: a score that ignores
// the worst tenth of the pairs (scan parts the model does not explain).
#include <algorithm>
#include <vector>

namespace humanfit {

// Mean of the smallest 90% of the values (0 for none).
inline double trimmedMean(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const size_t kept = std::max<size_t>(1, values.size() * 9 / 10);
  std::nth_element(values.begin(), values.begin() + (kept - 1), values.end());
  double sum = 0.0;
  for (size_t i = 0; i < kept; ++i) sum += values[i];
  return sum / static_cast<double>(kept);
}

}  // namespace humanfit
