#pragma once
// Internal: a helper of normal estimation, not part of humanfit's API (docs/library.md).
//
// A cache-friendly visiting order for point queries.

#include <vector>

#include "humanfit/core/mesh.h"

namespace humanfit {

// The indices 0..#P-1 sorted along a Morton (Z-order) curve of the points' bounding box
// (10 bits per axis), so consecutive queries touch the same k-d tree leaves.
// Inputs: points  #P by 3, finite.
std::vector<int> mortonOrder(const Points& points);

}  // namespace humanfit
