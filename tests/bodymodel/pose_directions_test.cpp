// The tiled pose blend shapes: element access, conversion to and from dense matrices, and
// both products (the SIMD double kernel and the generic one Jets use) against a plain
// double loop, for row counts that do and do not fill the last tile.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <random>

#include "humanfit/bodymodel/pose_directions.h"

namespace humanfit {
namespace {

Eigen::MatrixXf randomMatrix(Eigen::Index rows, Eigen::Index columns, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  return Eigen::MatrixXf::NullaryExpr(rows, columns, [&] { return uniform(random); });
}

TEST(PoseDirectionsTest, HoldsEveryEntryOfTheDenseMatrix) {
  for (const Eigen::Index rows : {1, 31, 32, 33, 100}) {
    const Eigen::MatrixXf dense = randomMatrix(rows, 18, static_cast<unsigned>(rows));
    PoseDirections directions(dense);
    EXPECT_EQ(directions.rows(), rows);
    EXPECT_EQ(directions.cols(), 18);
    EXPECT_TRUE((directions.toMatrix().array() == dense.array()).all()) << rows << " rows";
    directions(rows - 1, 17) = 5.0f;
    EXPECT_EQ(directions.toMatrix()(rows - 1, 17), 5.0f);
    EXPECT_NE(directions, PoseDirections(dense));
    // Built from double: each entry rounded to the nearest float.
    EXPECT_EQ(PoseDirections(dense.cast<double>()), PoseDirections(dense));
  }
  const PoseDirections zero(70, 9);
  EXPECT_TRUE((zero.toMatrix().array() == 0.0f).all());
  const PoseDirections none(70, 0);
  EXPECT_EQ(none.cols(), 0);
}

TEST(PoseDirectionsTest, ProductsMatchAPlainLoop) {
  for (const Eigen::Index rows : {5, 32, 96, 121}) {
    const Eigen::Index columns = 207;
    const Eigen::MatrixXf dense = randomMatrix(rows, columns, 7);
    const PoseDirections directions(dense);
    std::mt19937 random(11);
    std::uniform_real_distribution<double> uniform(-2.0, 2.0);
    std::vector<double> x(columns), start(rows);
    for (double& value : x) value = uniform(random);
    for (double& value : start) value = uniform(random);
    std::vector<double> expected = start, fast = start;
    for (Eigen::Index r = 0; r < rows; ++r) {
      for (Eigen::Index c = 0; c < columns; ++c) expected[r] += static_cast<double>(dense(r, c)) * x[c];
    }
    directions.addProductTo(x.data(), fast.data());
    using Jet = ceres::Jet<double, 2>;
    std::vector<Jet> x_jet(columns), out_jet(rows);
    for (Eigen::Index c = 0; c < columns; ++c) x_jet[c] = Jet(x[c], static_cast<int>(c % 2));
    for (Eigen::Index r = 0; r < rows; ++r) out_jet[r] = Jet(start[r]);
    directions.addProductTo(x_jet.data(), out_jet.data());
    for (Eigen::Index r = 0; r < rows; ++r) {
      EXPECT_NEAR(fast[r], expected[r], 1e-12) << "row " << r << " of " << rows;
      EXPECT_NEAR(out_jet[r].a, expected[r], 1e-12);
      // d out_r / d x_c is P(r, c): the derivative parts sum the even and odd columns.
      double even = 0.0;
      for (Eigen::Index c = 0; c < columns; c += 2) even += dense(r, c);
      EXPECT_NEAR(out_jet[r].v[0], even, 1e-12);
    }
  }
}

}  // namespace
}  // namespace humanfit
