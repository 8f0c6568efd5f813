// Partial scans (partial_scan.h, SelfCheckOptions::partial, NonrigidOptions'
// max_model_to_scan_distance): one-sidedness against its closed forms, the decisions and
// their reasons, and a self-check that judges a single view by what it could have seen.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "humanfit/core/error.h"
#include "humanfit/core/mesh_normals.h"
#include "humanfit/registration/nonrigid_refinement.h"
#include "humanfit/registration/partial_scan.h"
#include "humanfit/registration/self_check.h"
#include "test_support/default_model_body.h"
#include "test_support/default_model_test.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

// Points drawn uniformly by area on the unit sphere (z >= min_z), with their outward normals.
TriangleMesh sphereCap(int count, double min_z, uint64_t seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> z_of(min_z, 1.0), angle_of(0.0, 2.0 * M_PI);
  TriangleMesh cloud;
  cloud.vertices.resize(count, 3);
  for (int i = 0; i < count; ++i) {
    const double z = z_of(random), angle = angle_of(random), r = std::sqrt(1.0 - z * z);
    cloud.vertices.row(i) << r * std::cos(angle), r * std::sin(angle),
        z;  // Archimedes: uniform in z is uniform by area
  }
  cloud.normals = cloud.vertices;
  return cloud;
}

PreparedScan prepared(const TriangleMesh& mesh) {
  PreparedScan scan;
  scan.mesh = mesh;
  return scan;
}

using PartialScanTest = testing::DefaultModelTest;

TEST_F(PartialScanTest, MeanNormalOfAClosedMeshIsZeroAndOfAHemisphereOneHalf) {
  // Area-weighted face normals of a closed surface sum to zero (divergence theorem).
  TriangleMesh body = testing::defaultModelMesh(BodyParameters::restPose(testing::defaultModel()));
  body.normals = vertexNormals(body.vertices, body.faces);
  EXPECT_LT(normalMeanLength(body), 1e-6);
  // The mean outward normal of a uniformly sampled hemisphere is half its axis
  // (integral of z over the unit hemisphere / its area = pi / 2 pi); the whole sphere's 0.
  EXPECT_NEAR(normalMeanLength(sphereCap(20000, 0.0, 1)), 0.5, 0.02);
  EXPECT_LT(normalMeanLength(sphereCap(20000, -1.0, 2)), 0.02);
  TriangleMesh no_normals = sphereCap(10, 0.0, 3);
  no_normals.normals.resize(0, 3);
  EXPECT_THROW(normalMeanLength(no_normals), Error);
}

TEST_F(PartialScanTest, OneSidedScansAreTakenAsPartialUnlessTheUserSaysOtherwise) {
  const PreparedScan hemisphere = prepared(sphereCap(5000, 0.0, 4));
  const PreparedScan sphere = prepared(sphereCap(5000, -1.0, 5));

  const PartialScan found = partialBeforeFit(hemisphere, PartialMode::Auto);
  EXPECT_TRUE(found.partial);
  EXPECT_THAT(found.reason, HasSubstr("one-sided"));
  EXPECT_NEAR(found.normal_mean, 0.5, 0.03);

  const PartialScan whole = partialBeforeFit(sphere, PartialMode::Auto);
  EXPECT_FALSE(whole.partial);
  EXPECT_THAT(whole.reason, HasSubstr("whole"));

  EXPECT_FALSE(partialBeforeFit(hemisphere, PartialMode::Whole).partial);
  const PartialScan given = partialBeforeFit(sphere, PartialMode::Partial);
  EXPECT_TRUE(given.partial);
  EXPECT_THAT(given.reason, HasSubstr("given as partial"));
}

TEST_F(PartialScanTest, ACropIsFoundWhenTheBodyExplainsTheScanButLacksScanItself) {
  SelfCheck check;
  check.measures.unexplained_scan_fraction = 0.01;
  check.measures.unsupported_result_fraction = 0.35;
  const PartialScan crop = partialAfterFit(check, SelfCheckOptions{}, 0.1);
  EXPECT_TRUE(crop.partial);
  EXPECT_THAT(crop.reason, HasSubstr("35.0% of the body has no scan"));
  EXPECT_DOUBLE_EQ(crop.normal_mean, 0.1);
  // Scan the body does not explain: a wrong fit, not a crop.
  check.measures.unexplained_scan_fraction = 0.08;
  EXPECT_FALSE(partialAfterFit(check, SelfCheckOptions{}, 0.1).partial);
  // A whole body on the scan.
  check.measures.unexplained_scan_fraction = 0.01;
  check.measures.unsupported_result_fraction = 0.05;
  EXPECT_FALSE(partialAfterFit(check, SelfCheckOptions{}, 0.1).partial);
}

TEST_F(PartialScanTest, ModeNamesRoundTripAndUnknownOnesAreRefused) {
  for (PartialMode mode : {PartialMode::Auto, PartialMode::Partial, PartialMode::Whole}) {
    EXPECT_EQ(parsePartialMode(partialModeName(mode)), mode);
  }
  try {
    parsePartialMode("half");
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), HasSubstr("'auto', 'partial' or 'whole'"));
  }
}

// The front of a body (vertices whose normal has z > 0.2, as a camera in front sees it).
TriangleMesh frontOf(const TriangleMesh& body) {
  const Points normals = vertexNormals(body.vertices, body.faces);
  std::vector<int> rows;
  for (Eigen::Index v = 0; v < body.vertices.rows(); ++v) {
    if (normals(v, 2) > 0.2) rows.push_back(static_cast<int>(v));
  }
  TriangleMesh front;
  front.vertices.resize(static_cast<Eigen::Index>(rows.size()), 3);
  front.normals.resize(front.vertices.rows(), 3);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    front.vertices.row(k) = body.vertices.row(rows[k]);
    front.normals.row(k) = normals.row(rows[k]);
  }
  return front;
}

TEST_F(PartialScanTest, TheSelfCheckJudgesAViewByWhatItCouldHaveSeen) {
  const BodyModel& model = testing::defaultModel();
  const BodyParameters truth = BodyParameters::restPose(model);
  const TriangleMesh body = testing::defaultModelMesh(truth);
  const TriangleMesh view = frontOf(body);

  // As a whole scan the true body looks unsupported: its back has no scan (19% of it
  // farther than 2 cm: arms, hands and feet are thin enough for their front to be near).
  const SelfCheck whole = checkRegistration(model, view, body, truth);
  EXPECT_GT(whole.measures.unsupported_result_fraction, SelfCheckOptions{}.suspect_unsupported_result);
  EXPECT_NE(whole.status, RegistrationStatus::Ok) << whole.oneLine();

  // Judged by what the view could have seen it is ok. The vertices still counted and far
  // (9.5%) are on the flanks, past the view's edge but facing within 60 degrees of it.
  SelfCheckOptions partial;
  partial.partial = true;
  const SelfCheck seen = checkRegistration(model, view, body, truth, partial);
  EXPECT_EQ(seen.status, RegistrationStatus::Ok) << seen.oneLine();
  EXPECT_LT(seen.measures.unsupported_result_fraction, 0.12);

  // The same body 4 cm behind the view: every visible vertex is off the scan.
  BodyParameters behind = truth;
  behind.translation.z() -= 0.04;
  const SelfCheck off = checkRegistration(model, view, testing::defaultModelMesh(behind), behind, partial);
  EXPECT_EQ(off.status, RegistrationStatus::Failed) << off.oneLine();
  EXPECT_THAT(off.oneLine(), HasSubstr("the scan could have seen"));
}

// A unit sphere mesh (an icosahedron subdivided `levels` times, projected).
TriangleMesh unitSphere(int levels) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> vertices = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                                           {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  std::vector<Eigen::Vector3i> faces = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                        {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                        {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                        {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> midpoints;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto found = midpoints.find(key);
      if (found != midpoints.end()) return found->second;
      vertices.push_back(0.5 * (vertices[a] + vertices[b]));
      return midpoints[key] = static_cast<int>(vertices.size()) - 1;
    };
    std::vector<Eigen::Vector3i> finer;
    for (const Eigen::Vector3i& f : faces) {
      const int ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
      finer.insert(finer.end(), {{f[0], ab, ca}, {f[1], bc, ab}, {f[2], ca, bc}, {ab, bc, ca}});
    }
    faces = finer;
  }
  TriangleMesh mesh;
  mesh.vertices.resize(static_cast<Eigen::Index>(vertices.size()), 3);
  for (std::size_t v = 0; v < vertices.size(); ++v) mesh.vertices.row(v) = vertices[v].normalized().transpose();
  mesh.faces.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) mesh.faces.row(f) = faces[f].transpose();
  return mesh;
}

TEST_F(PartialScanTest, RefinementWithASupportLimitAndAnAnchorLeavesTheUnseenSideWhereItWas) {
  // The scan: the upper half (z > 0) of a sphere 3 cm larger; the start: the unit sphere.
  const TriangleMesh start = unitSphere(4);
  PointCloud scan;
  const TriangleMesh cap = sphereCap(6000, 0.0, 6);
  scan.points = 1.03 * cap.vertices;
  scan.normals = cap.normals;
  NonrigidOptions options;
  options.rounds = 4;
  const NonrigidResult free = refineNonrigid(start, scan, options);
  options.max_model_to_scan_distance = 0.05;
  options.unpaired_anchor_weight = 1.0;
  const NonrigidResult limited = refineNonrigid(start, scan, options);

  // Below z = -0.5 no vertex has scan within 5 cm. Without the limit and the anchor the
  // smooth displacement field carries them along with the seen side; with them they stay.
  double free_motion = 0.0, limited_motion = 0.0, seen_radius = 0.0;
  int far = 0, seen = 0;
  for (Eigen::Index v = 0; v < start.vertices.rows(); ++v) {
    if (start.vertices(v, 2) < -0.5) {
      free_motion += (free.mesh.vertices.row(v) - start.vertices.row(v)).norm();
      limited_motion += (limited.mesh.vertices.row(v) - start.vertices.row(v)).norm();
      ++far;
    } else if (start.vertices(v, 2) > 0.5) {
      seen_radius += limited.mesh.vertices.row(v).norm();
      ++seen;
    }
  }
  ASSERT_GT(far, 100);
  EXPECT_LT(limited_motion / far, 0.005);
  EXPECT_LT(limited_motion, 0.5 * free_motion);
  // The seen side still reaches the scan (radius 1.03 within 5 mm).
  EXPECT_NEAR(seen_radius / seen, 1.03, 0.005);
  options.max_model_to_scan_distance = -1.0;
  EXPECT_THROW(refineNonrigid(start, scan, options), Error);
  options.max_model_to_scan_distance = 0.05;
  options.unpaired_anchor_weight = -1.0;
  EXPECT_THROW(refineNonrigid(start, scan, options), Error);
}

}  // namespace
}  // namespace humanfit
