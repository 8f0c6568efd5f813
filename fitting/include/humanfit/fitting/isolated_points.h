#pragma once
// Isolated points: scattered outliers of a scan sit in space, an order of magnitude sparser
// than the sampled surface, so the distance from a point to its k-th nearest neighbour
// tells them apart (the statistic of PCL's StatisticalOutlierRemoval, here with a median
// reference): a point is isolated when that distance exceeds `factor` times its median
// over the scan.
#include <vector>

#include "humanfit/core/mesh.h"

namespace humanfit {

// Inputs:
//   points  #P by 3, finite
//   k       neighbours (>= 1); 8 suits scans of a few thousand points or more
//   factor  > 0; 3 keeps the sparsest surface regions of a uniform or depth scan
// Returns #P flags, 1 for isolated points. None is isolated when #P <= k. Throws
// humanfit::Error for k < 1 or factor <= 0.
std::vector<char> isolatedPoints(const Points& points, int k, double factor);

}  // namespace humanfit
