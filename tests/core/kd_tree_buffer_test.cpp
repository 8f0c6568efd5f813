// The non-allocating KdTree::kNearest overload (caller-provided arrays) used by normal
// estimation's hot loop: the same neighbours as the vector overload, k clamped to #P, and
// the same errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "humanfit/core/error.h"
#include "humanfit/core/kd_tree.h"
#include "test_support/random_points.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

TEST(KdTreeBufferTest, ArrayOverloadMatchesTheVectorOverload) {
  const Points points = testing::randomPoints(3000, 11);
  const Points queries = testing::randomPoints(200, 12);
  const KdTree tree(points);
  for (int k : {1, 16, 40}) {
    std::vector<int> expected_indices, indices(k, -1);
    std::vector<double> expected_distances, distances(k, -1.0);
    for (int q = 0; q < queries.rows(); ++q) {
      const Eigen::Vector3d query = queries.row(q).transpose();
      tree.kNearest(query, k, expected_indices, expected_distances);
      ASSERT_EQ(tree.kNearest(query, k, indices.data(), distances.data()), k);
      EXPECT_EQ(indices, expected_indices);
      EXPECT_EQ(distances, expected_distances);  // the same search: bit-identical
    }
  }
}

TEST(KdTreeBufferTest, KIsClampedAndErrorsAreReported) {
  const Points points = testing::randomPoints(5, 13);
  const KdTree tree(points);
  int indices[8];
  double distances[8];
  EXPECT_EQ(tree.kNearest(Eigen::Vector3d::Zero(), 8, indices, distances), 5);
  std::vector<int> sorted(indices, indices + 5);
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, (std::vector<int>{0, 1, 2, 3, 4}));
  try {
    tree.kNearest(Eigen::Vector3d::Zero(), 0, indices, distances);
    FAIL();
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), HasSubstr("k must be at least 1, got 0"));
  }
  try {
    tree.kNearest(Eigen::Vector3d(0.0, std::nan(""), 0.0), 3, indices, distances);
    FAIL();
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), HasSubstr("is not finite"));
  }
}

}  // namespace
}  // namespace humanfit
