#include "humanfit/render/color_map.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "humanfit/core/error.h"

namespace humanfit {

Rgb blueToRed(double fraction) {
  const double t = std::isnan(fraction) ? 1.0 : std::clamp(fraction, 0.0, 1.0);
  return {static_cast<std::uint8_t>(std::lround(255.0 * t)), 0,
          static_cast<std::uint8_t>(std::lround(255.0 * (1.0 - t)))};
}

Colors distanceColors(const Eigen::VectorXd& distances, double red_distance) {
  if (!(red_distance > 0.0)) {
    throw Error("distance colours: the red distance must be positive, got " + std::to_string(red_distance));
  }
  Colors colors(distances.size(), 3);
  for (Eigen::Index i = 0; i < distances.size(); ++i) {
    const Rgb colour = blueToRed(distances[i] / red_distance);
    colors.row(i) << colour.r, colour.g, colour.b;
  }
  return colors;
}

}  // namespace humanfit
