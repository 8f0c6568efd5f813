#include "humanfit/fitting/isolated_points.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "humanfit/core/error.h"
#include "humanfit/core/kd_tree.h"
#include "trimmed_mean.h"

namespace humanfit {

std::vector<char> isolatedPoints(const Points& points, int k, double factor) {
  if (k < 1 || !(factor > 0.0)) {
    throw Error("isolatedPoints: k must be >= 1 and factor > 0 (got k " + std::to_string(k) + ", factor " +
                std::to_string(factor) + ")");
  }
  const Eigen::Index count = points.rows();
  std::vector<char> isolated(static_cast<std::size_t>(count), 0);
  if (count <= k) return isolated;
  const KdTree tree(points);
  NeighborDistances squared;
  tree.kNearestAll(points, k + 1, &squared);  // each point finds itself first
  std::vector<double> reach(static_cast<std::size_t>(count));
  for (Eigen::Index i = 0; i < count; ++i) reach[i] = std::sqrt(squared(i, k));
  const double limit = factor * upperMedian(reach);
  for (Eigen::Index i = 0; i < count; ++i) isolated[i] = reach[i] > limit;
  return isolated;
}

}  // namespace humanfit
