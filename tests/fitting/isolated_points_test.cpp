// Isolated points (fitting/isolated_points.h) on a virtual scan of a random plausible body
// (seed 5): 4000 uniform surface points plus 10% outliers scattered in the body's grown
// bounding box, as the fitter's outliers mode meets them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "humanfit/bodymodel/model_io.h"
#include "humanfit/fitting/isolated_points.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "test_support/default_model_test.h"
#include "test_support/error_message.h"
#include "test_support/random_points.h"

namespace humanfit {
namespace {

using IsolatedPointsTest = testing::DefaultModelTest;

TEST_F(IsolatedPointsTest, FlagsScatteredOutliersAndKeepsTheSurface) {
  const BodyModel model = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  VirtualScanOptions options;
  options.num_points = 4400;
  options.outlier_fraction = 0.1;
  options.noise_mm = 2.0;
  options.seed = 5;
  const VirtualScan scan = virtualScanOfBody(model, randomPlausibleBody(model, 5), options);
  ASSERT_GT(scan.num_outliers, 400);
  const std::vector<char> isolated = isolatedPoints(scan.cloud.points, 8, 3.0);
  ASSERT_EQ(isolated.size(), static_cast<size_t>(scan.numPoints()));
  int outliers_flagged = 0, surface_flagged = 0;
  for (int i = 0; i < scan.numPoints(); ++i) {
    if (!isolated[i]) continue;
    (scan.source_faces[i] < 0 ? outliers_flagged : surface_flagged) += 1;
  }
  std::cout << outliers_flagged << " of " << scan.num_outliers << " outliers and " << surface_flagged << " of "
            << scan.numPoints() - scan.num_outliers << " surface points flagged\n";
  // The outliers that stay lie within a few centimetres of the body, among its points.
  EXPECT_GT(outliers_flagged, 0.8 * scan.num_outliers);
  EXPECT_LT(surface_flagged, 0.005 * (scan.numPoints() - scan.num_outliers));
}

TEST_F(IsolatedPointsTest, SmallSetsHaveNoneAndBadArgumentsAreRefused) {
  const Points three = testing::randomPoints(3, 5);
  EXPECT_EQ(isolatedPoints(three, 8, 3.0), std::vector<char>(3, 0));
  EXPECT_THAT(testing::errorMessage([&] { isolatedPoints(three, 0, 3.0); }), ::testing::HasSubstr("k must be >= 1"));
  EXPECT_THAT(testing::errorMessage([&] { isolatedPoints(three, 8, 0.0); }), ::testing::HasSubstr("factor > 0"));
}

}  // namespace
}  // namespace humanfit
