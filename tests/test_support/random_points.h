#pragma once
// Reproducible random point sets for the spatial-query tests.

#include <random>

#include "humanfit/core/mesh.h"

namespace humanfit::testing {

// `count` by 3 points drawn uniformly from the cube [-half_width, half_width]^3 by a
// std::mt19937 seeded with `seed` (the same points on every run).
inline Points randomPoints(int count, unsigned seed, double half_width = 1.0) {
  std::mt19937 generator(seed);
  std::uniform_real_distribution<double> uniform(-half_width, half_width);
  Points points(count, 3);
  for (int i = 0; i < count; ++i) {
    for (int j = 0; j < 3; ++j) points(i, j) = uniform(generator);
  }
  return points;
}

}  // namespace humanfit::testing
