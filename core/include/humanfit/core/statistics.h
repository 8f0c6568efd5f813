#pragma once
// Order statistics of a list of values, with one definition of a quantile for the whole
// project (reports, self-checks, tests and benchmarks).

#include <vector>

namespace humanfit {

// The p-quantile, 0 <= p <= 1: the element at index min(n - 1, floor(p * n)) of the values
// in ascending order (so the median of an even count is the upper middle value). Throws
// humanfit::Error for no values or p outside [0, 1].
double quantile(std::vector<double> values, double p);

// quantile(values, 0.5).
double median(std::vector<double> values);

}  // namespace humanfit
