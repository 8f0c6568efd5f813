#include <humanfit/core/error.h>
#include <humanfit/core/kd_tree.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "test_support/error_message.h"
#include "test_support/random_points.h"

namespace humanfit {
namespace {

using testing::errorMessage;
using ::testing::HasSubstr;
using testing::randomPoints;

// Squared distance summed in the same order as nanoflann's L2 metric.
double squaredDistance(const Points& points, int i, const Eigen::Vector3d& q) {
  const double dx = q.x() - points(i, 0);
  const double dy = q.y() - points(i, 1);
  const double dz = q.z() - points(i, 2);
  return dx * dx + dy * dy + dz * dz;
}

// All point indices sorted by distance to q (ties by index).
std::vector<std::pair<double, int>> bruteForceSorted(const Points& points, const Eigen::Vector3d& q) {
  std::vector<std::pair<double, int>> sorted;
  for (int i = 0; i < points.rows(); ++i) sorted.emplace_back(squaredDistance(points, i, q), i);
  std::sort(sorted.begin(), sorted.end());
  return sorted;
}

TEST(KdTree, NearestMatchesBruteForce) {
  const Points points = randomPoints(3000, 1);
  const Points queries = randomPoints(300, 2, 1.2);
  const KdTree tree(points);
  EXPECT_EQ(tree.size(), 3000);
  for (int q = 0; q < queries.rows(); ++q) {
    const Eigen::Vector3d query = queries.row(q).transpose();
    const auto expected = bruteForceSorted(points, query).front();
    double squared_distance = -1.0;
    EXPECT_EQ(tree.nearest(query, &squared_distance), expected.second);
    EXPECT_NEAR(squared_distance, expected.first, 1e-12);
    EXPECT_EQ(tree.nearest(query), expected.second);
  }
}

TEST(KdTree, KNearestMatchesBruteForceSorted) {
  const Points points = randomPoints(2000, 3);
  const Points queries = randomPoints(100, 4, 1.5);
  for (int leaf_size : {1, 10, 64}) {
    const KdTree tree(points, leaf_size);
    for (int k : {1, 7, 50}) {
      for (int q = 0; q < queries.rows(); ++q) {
        const Eigen::Vector3d query = queries.row(q).transpose();
        const auto expected = bruteForceSorted(points, query);
        std::vector<int> indices;
        std::vector<double> distances;
        tree.kNearest(query, k, indices, distances);
        ASSERT_EQ(indices.size(), static_cast<size_t>(k));
        ASSERT_EQ(distances.size(), static_cast<size_t>(k));
        for (int j = 0; j < k; ++j) {
          EXPECT_EQ(indices[j], expected[j].second) << "leaf " << leaf_size << " k " << k;
          EXPECT_NEAR(distances[j], expected[j].first, 1e-12);
        }
        EXPECT_TRUE(std::is_sorted(distances.begin(), distances.end()));
      }
    }
  }
}

TEST(KdTree, KIsClampedToThePointCount) {
  const Points points = randomPoints(5, 5);
  const KdTree tree(points);
  const Eigen::Vector3d query(0.1, 0.2, 0.3);
  std::vector<int> indices;
  std::vector<double> distances;
  tree.kNearest(query, 10, indices, distances);
  const auto expected = bruteForceSorted(points, query);
  ASSERT_EQ(indices.size(), 5u);
  for (int j = 0; j < 5; ++j) {
    EXPECT_EQ(indices[j], expected[j].second);
    EXPECT_NEAR(distances[j], expected[j].first, 1e-12);
  }
  NeighborDistances all_distances;
  const NeighborIndices all = tree.kNearestAll(points, 10, &all_distances);
  EXPECT_EQ(all.rows(), 5);
  EXPECT_EQ(all.cols(), 5);
  EXPECT_EQ(all_distances.cols(), 5);
}

TEST(KdTree, RadiusSearchSetsEqualBruteForce) {
  const Points points = randomPoints(3000, 6);
  const Points queries = randomPoints(200, 7, 1.1);
  const KdTree tree(points);
  for (double radius : {0.05, 0.2, 0.6}) {
    for (int q = 0; q < queries.rows(); ++q) {
      const Eigen::Vector3d query = queries.row(q).transpose();
      std::vector<std::pair<double, int>> expected;
      for (const auto& entry : bruteForceSorted(points, query)) {
        if (entry.first < radius * radius) expected.push_back(entry);
      }
      std::vector<int> indices;
      std::vector<double> distances;
      tree.radiusSearch(query, radius, indices, distances);
      ASSERT_EQ(indices.size(), expected.size()) << "radius " << radius << " query " << q;
      ASSERT_EQ(distances.size(), expected.size());
      EXPECT_TRUE(std::is_sorted(distances.begin(), distances.end()));
      std::vector<int> found_set = indices;
      std::vector<int> expected_set;
      for (const auto& entry : expected) expected_set.push_back(entry.second);
      std::sort(found_set.begin(), found_set.end());
      std::sort(expected_set.begin(), expected_set.end());
      EXPECT_EQ(found_set, expected_set);
      for (size_t j = 0; j < indices.size(); ++j) {
        EXPECT_NEAR(distances[j], squaredDistance(points, indices[j], query), 1e-12);
        EXPECT_LT(distances[j], radius * radius);
      }
    }
  }
}

TEST(KdTree, RadiusIsADistanceNotASquaredDistance) {
  Points points(3, 3);
  points << 0, 0, 0,  //
      0.5, 0, 0,      //
      0, 0, 2.0;
  const KdTree tree(points);
  std::vector<int> indices;
  std::vector<double> distances;
  // A squared radius of 0.6 * 0.6 = 0.36 would miss the point at distance 0.5.
  tree.radiusSearch(Eigen::Vector3d::Zero(), 0.6, indices, distances);
  EXPECT_EQ(indices, (std::vector<int>{0, 1}));
  EXPECT_EQ(distances, (std::vector<double>{0.0, 0.25}));
  // Strictly inside: a point exactly at the radius is excluded.
  tree.radiusSearch(Eigen::Vector3d::Zero(), 0.5, indices, distances);
  EXPECT_EQ(indices, (std::vector<int>{0}));
  tree.radiusSearch(Eigen::Vector3d(10, 10, 10), 1.0, indices, distances);
  EXPECT_TRUE(indices.empty());
  EXPECT_TRUE(distances.empty());
}

TEST(KdTree, BatchQueriesEqualSingleQueries) {
  const Points points = randomPoints(4000, 8);
  const Points queries = randomPoints(9000, 9, 1.3);  // enough rows to use several threads
  const KdTree tree(points);
  Eigen::VectorXd distances;
  const Eigen::VectorXi nearest = tree.nearestIndices(queries, &distances);
  ASSERT_EQ(nearest.size(), queries.rows());
  ASSERT_EQ(distances.size(), queries.rows());
  NeighborDistances k_distances;
  const NeighborIndices k_nearest = tree.kNearestAll(queries, 4, &k_distances);
  ASSERT_EQ(k_nearest.rows(), queries.rows());
  ASSERT_EQ(k_nearest.cols(), 4);
  for (int q = 0; q < queries.rows(); ++q) {
    const Eigen::Vector3d query = queries.row(q).transpose();
    double squared_distance = 0.0;
    ASSERT_EQ(nearest[q], tree.nearest(query, &squared_distance));
    EXPECT_EQ(distances[q], squared_distance);
    std::vector<int> indices;
    std::vector<double> single_distances;
    tree.kNearest(query, 4, indices, single_distances);
    for (int j = 0; j < 4; ++j) {
      ASSERT_EQ(k_nearest(q, j), indices[j]);
      EXPECT_EQ(k_distances(q, j), single_distances[j]);
    }
  }
  EXPECT_EQ(tree.nearestIndices(Points(0, 3)).size(), 0);
}

TEST(KdTree, QueriesAtDataPointsFindThemselves) {
  Points points = randomPoints(500, 10);
  points.row(7) = points.row(3);  // a duplicate
  const KdTree tree(points);
  Eigen::VectorXd distances;
  const Eigen::VectorXi nearest = tree.nearestIndices(points, &distances);
  for (int i = 0; i < points.rows(); ++i) {
    EXPECT_EQ(distances[i], 0.0);
    if (i != 3 && i != 7) {
      EXPECT_EQ(nearest[i], i);
    }
  }
  EXPECT_TRUE(nearest[3] == 3 || nearest[3] == 7);
}

TEST(KdTree, OwnsACopyAndMoves) {
  Points points = randomPoints(100, 11);
  const Eigen::Vector3d query = points.row(42).transpose();
  KdTree tree(points);
  points.setZero();  // the tree must not see this
  EXPECT_EQ(tree.nearest(query), 42);
  EXPECT_EQ(tree.points().row(42).transpose(), query);
  KdTree moved(std::move(tree));
  EXPECT_EQ(moved.nearest(query), 42);
  KdTree assigned(randomPoints(3, 12));
  assigned = std::move(moved);
  EXPECT_EQ(assigned.nearest(query), 42);
  EXPECT_EQ(assigned.size(), 100);
}

TEST(KdTree, BuildsFromMeshesAndClouds) {
  TriangleMesh mesh;
  mesh.vertices = randomPoints(50, 13);
  const KdTree mesh_tree(mesh);
  EXPECT_EQ(mesh_tree.size(), 50);
  EXPECT_EQ(mesh_tree.points(), mesh.vertices);
  PointCloud cloud;
  cloud.points = randomPoints(60, 14);
  const KdTree cloud_tree(cloud, 4);
  EXPECT_EQ(cloud_tree.size(), 60);
  EXPECT_EQ(cloud_tree.nearest(cloud.points.row(59).transpose()), 59);
}

TEST(KdTree, ReportsInvalidInput) {
  EXPECT_THAT(errorMessage([] { KdTree tree{Points(0, 3)}; }), HasSubstr("empty point set"));
  EXPECT_THAT(errorMessage([] { KdTree tree{TriangleMesh()}; }), HasSubstr("0 points given"));
  Points points = randomPoints(10, 15);
  points(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(errorMessage([&] { KdTree tree(points); }), HasSubstr("point 3 ("));
  points(3, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THAT(errorMessage([&] { KdTree tree(points); }), HasSubstr("is not finite"));
  EXPECT_THAT(errorMessage([] { KdTree tree(randomPoints(10, 16), 0); }),
              HasSubstr("leaf_size must be at least 1, got 0"));

  const KdTree tree(randomPoints(10, 17));
  std::vector<int> indices;
  std::vector<double> distances;
  EXPECT_THAT(errorMessage([&] { tree.kNearest(Eigen::Vector3d::Zero(), 0, indices, distances); }),
              HasSubstr("k must be at least 1, got 0"));
  EXPECT_THAT(errorMessage([&] { tree.kNearestAll(randomPoints(3, 18), -2); }), HasSubstr("got -2"));
  EXPECT_THAT(errorMessage([&] { tree.radiusSearch(Eigen::Vector3d::Zero(), -0.1, indices, distances); }),
              HasSubstr("radius must be a finite distance >= 0"));
  EXPECT_THAT(errorMessage([&] { tree.radiusSearch(Eigen::Vector3d::Zero(), std::nan(""), indices, distances); }),
              HasSubstr("radius"));
  const Eigen::Vector3d bad_query(0, std::numeric_limits<double>::infinity(), 0);
  EXPECT_THAT(errorMessage([&] { tree.nearest(bad_query); }), HasSubstr("query point (0, inf, 0)"));
  Points queries = randomPoints(5, 19);
  queries(2, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(errorMessage([&] { tree.nearestIndices(queries); }), HasSubstr("query 2 (nan"));
  EXPECT_THAT(errorMessage([&] { tree.kNearestAll(queries, 2); }), HasSubstr("query 2"));
}

}  // namespace
}  // namespace humanfit
