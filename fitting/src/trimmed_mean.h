#pragma once
// Shared by the initial alignment and the fitter's front/back trial: a score that ignores
// the worst pairs (scan parts the model does not explain, outliers).
#include <algorithm>
#include <limits>
#include <utility>
#include <vector>

namespace humanfit {

// The element of rank size/2 (the median for an odd count, the upper middle otherwise);
// the values must not be empty.
inline double upperMedian(std::vector<double> values) {
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

// The share of pairs a fit score keeps (trimmedMean's kept_fraction): 0.9 for clean scans;
// the outliers mode keeps half, so a scan with up to 20% outliers still scores by body points.
inline double scoreKeptFraction(bool outliers) { return outliers ? 0.5 : 0.9; }

// Mean of the smallest `kept_fraction` of the values (0 for none).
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
  return std::max(min_cutoff, factor * 1.4826 * upperMedian(std::move(lengths)));
}

}  // namespace humanfit
