// The global sign of MST-oriented normals: decided by the whole surface, not by the few
// points farthest from its centroid, which on a scan are outliers with poor normals.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "humanfit/fitting/normal_estimation.h"
#include "humanfit/fitting/normal_orientation.h"
#include "synthetic_surfaces.h"

namespace humanfit {
namespace {

// A unit sphere of 2000 points with exact normals of random signs, and a spike of 15
// points standing on its north pole (z from 1.02 to 1.30) whose normals are wrong in the
// way an outlier's are: nearly tangent to the sphere, the farthest point's tilted away from
// the centre and the others towards it, so the spike carries an inward sign to the sphere.
struct SphereWithSpike {
  Points points;
  Points normals;
  int num_sphere = 2000;
};

SphereWithSpike sphereWithSpike() {
  const testing::SyntheticScan sphere = testing::sampleSphere(2000);
  constexpr int kSpike = 15;
  SphereWithSpike scan;
  scan.points.resize(scan.num_sphere + kSpike, 3);
  scan.normals.resize(scan.num_sphere + kSpike, 3);
  scan.points.topRows(scan.num_sphere) = sphere.points;
  std::mt19937 random(11);
  for (int i = 0; i < scan.num_sphere; ++i) {
    scan.normals.row(i) = sphere.true_normals.row(i) * (random() % 2 ? 1.0 : -1.0);
  }
  for (int s = 0; s < kSpike; ++s) {
    const int i = scan.num_sphere + s;
    scan.points.row(i) << 0.0, 0.0, 1.02 + 0.02 * s;
    const double tilt = s + 1 == kSpike ? 0.4 : -0.5;  // radians out of the sphere's tangent plane
    scan.normals.row(i) << std::cos(tilt), 0.0, std::sin(tilt);
  }
  return scan;
}

TEST(NormalOrientationSign, OutliersFarthestFromTheCentroidDoNotTurnTheSurfaceInward) {
  SphereWithSpike scan = sphereWithSpike();
  orientNormals(scan.points, scan.normals);
  int outward = 0;
  for (int i = 0; i < scan.num_sphere; ++i) outward += scan.normals.row(i).dot(scan.points.row(i)) > 0.0;
  EXPECT_EQ(outward, scan.num_sphere);
}

TEST(NormalOrientationSign, TheSignDoesNotDependOnTheInputSigns) {
  SphereWithSpike scan = sphereWithSpike();
  Points flipped = -scan.normals;
  orientNormals(scan.points, scan.normals);
  orientNormals(scan.points, flipped);
  EXPECT_TRUE((flipped.array() == scan.normals.array()).all());
}

// A scan's case: a unit sphere of 60000 points with 2 mm noise and 15000 outliers
// within 20 cm of it. The outliers are the points farthest from the centre and their
// robust normals (k = 30) are poor; the sign must still come out outward on the surface.
// Labelled e2e (tests/CMakeLists.txt): a few seconds.
TEST(NormalOrientationSign, RobustNormalsOfASphereWithNearSurfaceOutliersPointOutward) {
  constexpr int kSurface = 60000, kOutliers = 15000;
  std::mt19937 random(4);  // one of the samples whose sign the farthest outlier decided wrongly
  std::normal_distribution<double> gaussian(0.0, 1.0);
  std::uniform_real_distribution<double> shell(0.8, 1.2);
  Points points(kSurface + kOutliers, 3);
  for (int i = 0; i < kSurface + kOutliers; ++i) {
    Eigen::RowVector3d direction;
    do {
      direction << gaussian(random), gaussian(random), gaussian(random);
    } while (direction.norm() < 1e-9);
    direction.normalize();
    if (i < kSurface) {
      points.row(i) = direction + 0.002 * Eigen::RowVector3d(gaussian(random), gaussian(random), gaussian(random));
    } else {
      points.row(i) = shell(random) * direction;
    }
  }
  NormalEstimationOptions options;
  options.method = NormalMethod::Robust;
  options.k = 30;
  Points normals = estimateNormals(points, options).normals;
  orientNormals(points, normals);
  int outward = 0;
  for (int i = 0; i < kSurface; ++i) outward += normals.row(i).dot(points.row(i)) > 0.0;
  std::cout << "sphere with outliers: " << outward << " of " << kSurface << " surface normals outward\n";
  EXPECT_GT(outward, 0.999 * kSurface);
}

}  // namespace
}  // namespace humanfit
