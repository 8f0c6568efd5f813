#include "humanfit/fitting/internal/spatial_order.h"

#include <algorithm>
#include <cstdint>
#include <numeric>

namespace humanfit {
namespace {

// Spreads the low 10 bits of x to every third bit.
std::uint32_t spreadBits(std::uint32_t x) {
  x &= 0x3ff;
  x = (x | (x << 16)) & 0x030000ff;
  x = (x | (x << 8)) & 0x0300f00f;
  x = (x | (x << 4)) & 0x030c30c3;
  x = (x | (x << 2)) & 0x09249249;
  return x;
}

}  // namespace

std::vector<int> mortonOrder(const Points& points) {
  const int n = static_cast<int>(points.rows());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  if (n == 0) return order;
  const Eigen::RowVector3d lower = points.colwise().minCoeff();
  const double extent = std::max((points.colwise().maxCoeff() - lower).maxCoeff(), 1e-300);
  std::vector<std::uint32_t> codes(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::RowVector3d cell = (points.row(i) - lower) * (1023.0 / extent);
    codes[i] = spreadBits(static_cast<std::uint32_t>(cell[0])) |
               (spreadBits(static_cast<std::uint32_t>(cell[1])) << 1) |
               (spreadBits(static_cast<std::uint32_t>(cell[2])) << 2);
  }
  std::sort(order.begin(), order.end(), [&](int a, int b) { return codes[a] < codes[b]; });
  return order;
}

}  // namespace humanfit
