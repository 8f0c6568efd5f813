#pragma once
// Shared by the initial alignment and the fitter's front/back trial: a score that ignores
// the worst pairs (scan parts the model does not explain, outliers).
#include <algorithm>
#include <limits>
#include <vector>

namespace humanfit {

// Mean of the smallest `kept_fraction` of the values (0 for none). 0.9 for clean scans; the
// outliers mode keeps half (a scan with up to 20% outliers still scores by body points).
inline double trimmedMean(std::vector<double> values, double kept_fraction = 0.9) {
  if (values.empty()) return 0.0;
  const size_t kept = std::max<size_t>(1, static_cast<size_t>(static_cast<double>(values.size()) * kept_fraction));
  std::nth_element(values.begin(), values.begin() + (kept - 1), values.end());
  double sum = 0.0;
  for (size_t i = 0; i < kept; ++i) sum += values[i];
  return sum / static_cast<double>(kept);
}

// Outlier cutoff for pair lengths: `factor` robust standard deviations (1.4826 times the
// median absolute length), at least `min_cutoff` (infinity for no lengths).
inline double robustLengthCutoff(std::vector<double> lengths, double factor, double min_cutoff) {
  if (lengths.empty()) return std::numeric_limits<double>::infinity();
  std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
  return std::max(min_cutoff, factor * 1.4826 * lengths[lengths.size() / 2]);
}

}  // namespace humanfit
