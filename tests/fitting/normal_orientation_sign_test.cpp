// The global sign of MST-oriented normals: decided at a point on the surface, not at the few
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
  std::mt19937 random(4);  // a sample whose sign the farthest point (an outlier) decided wrongly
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

// One view of two separate parts, every true normal facing the camera at +Z: a convex cap
// of a sphere (radius 0.3 m, 60 degrees around +Z, 3000 points) and, 1 m beside it, a bowl
// (the inside of a sphere's cap, 30 degrees around -Z, 600 points). The bowl's normals
// point towards its own centroid's side, so its own seed turns them away from the camera.
struct TwoPartView {
  Points points;
  Points true_normals;
  int num_cap = 3000;
};

TwoPartView twoPartView() {
  TwoPartView view;
  const int num_bowl = 600;
  view.points.resize(view.num_cap + num_bowl, 3);
  view.true_normals.resize(view.num_cap + num_bowl, 3);
  // Even points on a spherical cap of the given half-angle around +Z (Fibonacci spiral).
  const auto cap = [](int i, int count, double half_angle) {
    const double z = 1.0 - (1.0 - std::cos(half_angle)) * (i + 0.5) / count;
    const double ring = std::sqrt(1.0 - z * z), angle = 2.399963229728653 * i;
    return Eigen::RowVector3d(ring * std::cos(angle), ring * std::sin(angle), z);
  };
  for (int i = 0; i < view.num_cap; ++i) {
    const Eigen::RowVector3d direction = cap(i, view.num_cap, M_PI / 3.0);
    view.points.row(i) = 0.3 * direction;
    view.true_normals.row(i) = direction;
  }
  for (int i = 0; i < num_bowl; ++i) {
    const Eigen::RowVector3d direction = cap(i, num_bowl, M_PI / 6.0);
    view.points.row(view.num_cap + i) = Eigen::RowVector3d(1.0, 0.0, 0.3) - 0.3 * direction;
    view.true_normals.row(view.num_cap + i) = direction;
  }
  return view;
}

int normalsFacingTheCamera(const Points& normals, const TwoPartView& view, int begin, int end) {
  int facing = 0;
  for (int i = begin; i < end; ++i) facing += normals.row(i).dot(view.true_normals.row(i)) > 0.0;
  return facing;
}

TEST(NormalOrientationSign, TheComponentsOfASingleViewAllFaceTheSameWay) {
  const TwoPartView view = twoPartView();
  const int total = static_cast<int>(view.points.rows());
  std::mt19937 random(3);
  Points normals = view.true_normals;
  for (int i = 0; i < total; ++i) normals.row(i) *= random() % 2 ? 1.0 : -1.0;
  Points own_seeds = normals;
  const NormalOrientationSummary summary = orientNormals(view.points, normals);
  ASSERT_EQ(summary.num_components, 2);
  // The cap's normals all one way (which way is the cap's seed's call), the bowl's the same.
  const int cap_facing = normalsFacingTheCamera(normals, view, 0, view.num_cap);
  const int bowl_facing = normalsFacingTheCamera(normals, view, view.num_cap, total);
  EXPECT_TRUE(cap_facing == 0 || cap_facing == view.num_cap) << cap_facing;
  EXPECT_EQ(bowl_facing, cap_facing == 0 ? 0 : total - view.num_cap);
  // Without the rule, the bowl's own seed turns it against the cap.
  NormalOrientationOptions each_on_its_own;
  each_on_its_own.one_sided_mean = 1.0;
  orientNormals(view.points, own_seeds, each_on_its_own);
  const int cap_alone = normalsFacingTheCamera(own_seeds, view, 0, view.num_cap);
  const int bowl_alone = normalsFacingTheCamera(own_seeds, view, view.num_cap, total);
  EXPECT_EQ(bowl_alone, cap_alone == 0 ? total - view.num_cap : 0) << cap_alone << " " << bowl_alone;
}

}  // namespace
}  // namespace humanfit
