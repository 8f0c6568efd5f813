// The virtual scanner on the default body: every ground-truth point reconstructs its scan
// point, noise has the stated spread along the stated direction, outliers have the stated
// fraction, depth views see only the nearest front-facing surface, holes remove what they
// should, remeshes have another connectivity on the body, and bad options are refused.
// Seeds are fixed (body seed 3, scan seeds as written), so every run checks the same scans.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <set>

#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/pose_prior.h"
#include "humanfit/core/closest_point.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/core/ray_cast.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "test_support/default_model_test.h"
#include "test_support/error_message.h"

namespace humanfit {
namespace {

using testing::errorMessage;
using ::testing::HasSubstr;

class VirtualScannerTest : public testing::DefaultModelTest {
 protected:
  static void SetUpTestSuite() {
    if (!testing::haveDefaultModel()) return;
    model_ = new BodyModel(loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL));
    body_ = new BodyParameters(randomPlausibleBody(*model_, 3));
  }
  static void TearDownTestSuite() {
    delete body_;
    delete model_;
  }
  static VirtualScan scan(const VirtualScanOptions& options) { return virtualScanOfBody(*model_, *body_, options); }
  static VirtualScanOptions surfaceOptions(int num_points) {
    VirtualScanOptions options;
    options.num_points = num_points;
    return options;
  }
  // Small images keep the depth tests fast; 4 views.
  static VirtualScanOptions depthOptions() {
    VirtualScanOptions options;
    options.mode = ScanMode::DepthViews;
    options.image_width = 160;
    options.image_height = 120;
    return options;
  }
  // Largest distance of a scan point from its ground-truth surface point.
  static double largestTruthError(const VirtualScan& scan) {
    double largest = 0.0;
    for (int i = 0; i < scan.numPoints(); ++i) {
      if (scan.source_faces[i] < 0) continue;
      largest = std::max(largest, (scan.cloud.points.row(i).transpose() - scan.sourcePoint(i)).norm());
    }
    return largest;
  }
  static Eigen::Vector3d faceNormal(const TriangleMesh& mesh, int face) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(face, 0)).transpose();
    const Eigen::Vector3d b = mesh.vertices.row(mesh.faces(face, 1)).transpose();
    const Eigen::Vector3d c = mesh.vertices.row(mesh.faces(face, 2)).transpose();
    return (b - a).cross(c - a).normalized();
  }
  // Sample standard deviation of the residuals along `directions` (unit, one per point).
  static double spreadAlong(const VirtualScan& scan, const std::vector<Eigen::Vector3d>& directions,
                            double* largest_across) {
    double sum = 0.0, sum_squares = 0.0;
    *largest_across = 0.0;
    for (int i = 0; i < scan.numPoints(); ++i) {
      const Eigen::Vector3d residual = scan.cloud.points.row(i).transpose() - scan.sourcePoint(i);
      const double along = residual.dot(directions[i]);
      sum += along;
      sum_squares += along * along;
      *largest_across = std::max(*largest_across, (residual - along * directions[i]).norm());
    }
    const double n = scan.numPoints();
    return std::sqrt((sum_squares - sum * sum / n) / (n - 1));
  }
  static BodyModel* model_;
  static BodyParameters* body_;
};
BodyModel* VirtualScannerTest::model_ = nullptr;
BodyParameters* VirtualScannerTest::body_ = nullptr;

TEST_F(VirtualScannerTest, SurfaceSamplesAreExactlyOnTheirSourcePoints) {
  const VirtualScan result = scan(surfaceOptions(4000));
  ASSERT_EQ(result.numPoints(), 4000);
  EXPECT_EQ(result.num_outliers, 0);
  EXPECT_FALSE(result.cloud.hasNormals());
  EXPECT_EQ(result.surface.numFaces(), model_->numFaces());
  EXPECT_EQ((result.surface.vertices - posedMesh(*model_, *body_).vertices).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(result.parameters.pose, body_->pose);
  EXPECT_LT(largestTruthError(result), 1e-9);
  EXPECT_GE(result.source_barycentric.minCoeff(), 0.0);
  EXPECT_LT((result.source_barycentric.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-12);
  // Uniform by area: the share of points above the body's middle matches that area's share.
  const double middle = 0.5 * (result.surface.vertices.col(1).minCoeff() + result.surface.vertices.col(1).maxCoeff());
  double area_above = 0.0, area_total = 0.0;
  std::vector<char> face_above(result.surface.numFaces());
  for (int f = 0; f < result.surface.numFaces(); ++f) {
    const Eigen::Vector3d a = result.surface.vertices.row(result.surface.faces(f, 0)).transpose();
    const Eigen::Vector3d b = result.surface.vertices.row(result.surface.faces(f, 1)).transpose();
    const Eigen::Vector3d c = result.surface.vertices.row(result.surface.faces(f, 2)).transpose();
    const double area = 0.5 * (b - a).cross(c - a).norm();
    face_above[f] = (a.y() + b.y() + c.y()) / 3.0 > middle;
    area_total += area;
    if (face_above[f]) area_above += area;
  }
  double points_above = 0.0;
  for (int i = 0; i < result.numPoints(); ++i) points_above += face_above[result.source_faces[i]];
  const double expected = area_above / area_total;
  // Within 4 binomial standard deviations.
  EXPECT_NEAR(points_above / 4000.0, expected, 4.0 * std::sqrt(expected * (1.0 - expected) / 4000.0));
}

TEST_F(VirtualScannerTest, SurfaceNoiseIsGaussianAlongTheNormal) {
  VirtualScanOptions options = surfaceOptions(5000);
  options.noise_mm = 2.0;
  options.include_normals = true;
  const VirtualScan result = scan(options);
  std::vector<Eigen::Vector3d> normals;
  for (int i = 0; i < result.numPoints(); ++i) {
    normals.push_back(faceNormal(result.surface, result.source_faces[i]));
    EXPECT_LT((result.cloud.normals.row(i).transpose() - normals.back()).norm(), 1e-9) << "point " << i;
  }
  double largest_across = 0.0;
  EXPECT_NEAR(spreadAlong(result, normals, &largest_across), 0.002, 0.0002);
  EXPECT_LT(largest_across, 1e-9);
}

TEST_F(VirtualScannerTest, OutlierFractionIsExact) {
  VirtualScanOptions options = surfaceOptions(4000);
  options.outlier_fraction = 0.2;
  options.near_surface_outlier_share = 0.5;
  const VirtualScan result = scan(options);
  ASSERT_EQ(result.numPoints(), 4000);
  ASSERT_EQ(result.num_outliers, 800);
  EXPECT_EQ((result.source_faces.array() < 0).count(), 800);
  // Outliers are spread through the cloud, not appended.
  int outliers_in_first_half = 0;
  for (int i = 0; i < 2000; ++i) outliers_in_first_half += result.source_faces[i] < 0;
  EXPECT_GT(outliers_in_first_half, 300);
  EXPECT_LT(outliers_in_first_half, 500);
  // Half are near the surface (within 100 mm of it), all lie in the enlarged box.
  const MeshClosestPoint closest(result.surface);
  const Eigen::RowVector3d lower = result.surface.vertices.colwise().minCoeff();
  const Eigen::RowVector3d upper = result.surface.vertices.colwise().maxCoeff();
  const Eigen::RowVector3d margin = 0.25 * (upper - lower);
  int near_surface = 0;
  for (int i = 0; i < result.numPoints(); ++i) {
    if (result.source_faces[i] >= 0) continue;
    const Eigen::RowVector3d point = result.cloud.points.row(i);
    EXPECT_TRUE((point.array() >= (lower - margin).array() - 1e-12).all() &&
                (point.array() <= (upper + margin).array() + 1e-12).all())
        << "outlier " << i;
    near_surface += std::sqrt(closest.closest(point.transpose()).squared_distance) <= 0.1 + 1e-9;
  }
  EXPECT_GE(near_surface, 400);

  // Depth views with holes: outliers are still the stated fraction of the final cloud.
  VirtualScanOptions depth = depthOptions();
  depth.outlier_fraction = 0.1;
  depth.num_holes = 4;
  const VirtualScan depth_scan = scan(depth);
  const int total = depth_scan.numPoints();
  EXPECT_EQ((depth_scan.source_faces.array() < 0).count(), depth_scan.num_outliers);
  EXPECT_LE(std::abs(depth_scan.num_outliers - 0.1 * total), 1.0);
}

TEST_F(VirtualScannerTest, DepthViewsSeeTheNearestFrontFacingSurface) {
  const VirtualScan result = scan(depthOptions());
  ASSERT_EQ(result.view_positions.rows(), 4);
  ASSERT_EQ(result.sensor_positions.rows(), result.numPoints());
  EXPECT_LT(largestTruthError(result), 1e-9);
  // Cameras on a horizontal ring 2.5 m from the body's vertical axis, view 0 in front (+Z).
  const Eigen::RowVector3d lower = result.surface.vertices.colwise().minCoeff();
  const Eigen::RowVector3d upper = result.surface.vertices.colwise().maxCoeff();
  const Eigen::RowVector3d centre = 0.5 * (lower + upper);
  for (int v = 0; v < 4; ++v) {
    const Eigen::RowVector3d offset = result.view_positions.row(v) - centre;
    EXPECT_NEAR(std::hypot(offset.x(), offset.z()), 2.5, 1e-12);
    EXPECT_NEAR(result.view_positions(v, 1), lower.y() + 0.72 * (upper.y() - lower.y()), 1e-12);
  }
  EXPECT_GT(result.view_positions(0, 2) - centre.z(), 2.49);
  std::vector<int> per_view(4, 0);
  const double min_cosine = std::cos(80.0 * M_PI / 180.0);
  for (int i = 0; i < result.numPoints(); ++i) {
    ++per_view[result.view_indices[i]];
    const Eigen::Vector3d point = result.cloud.points.row(i).transpose();
    const Eigen::Vector3d sensor = result.sensor_positions.row(i).transpose();
    const Eigen::Vector3d to_sensor = (sensor - point).normalized();
    EXPECT_GE(faceNormal(result.surface, result.source_faces[i]).dot(to_sensor), min_cosine - 1e-9) << "point " << i;
  }
  for (int v = 0; v < 4; ++v) EXPECT_GT(per_view[v], 700) << "view " << v;
  // Nothing lies between a sensor and its points: every face is tested (no hierarchy).
  int checked = 0;
  for (int i = 0; i < result.numPoints(); i += 37, ++checked) {
    const Eigen::Vector3d point = result.cloud.points.row(i).transpose();
    const Eigen::Vector3d sensor = result.sensor_positions.row(i).transpose();
    const double distance = (point - sensor).norm();
    const Eigen::Vector3d ray = (point - sensor) / distance;
    for (int f = 0; f < result.surface.numFaces(); ++f) {
      double t = 0.0;
      Eigen::Vector3d barycentric;
      if (f == result.source_faces[i]) continue;
      if (rayTriangleIntersection(sensor, ray, result.surface.vertices.row(result.surface.faces(f, 0)).transpose(),
                                  result.surface.vertices.row(result.surface.faces(f, 1)).transpose(),
                                  result.surface.vertices.row(result.surface.faces(f, 2)).transpose(), t,
                                  barycentric)) {
        ASSERT_GE(t, distance - 1e-9) << "point " << i << " is hidden by face " << f;
      }
    }
  }
  EXPECT_GT(checked, 100);

  // A single partial view: only view 0, fewer points, the same front-facing rule.
  VirtualScanOptions partial = depthOptions();
  partial.partial = true;
  const VirtualScan front = scan(partial);
  ASSERT_EQ(front.view_positions.rows(), 1);
  EXPECT_EQ(front.view_indices.maxCoeff(), 0);
  EXPECT_EQ(front.numPoints(), per_view[0]);
}

// Seen vertices: a dense uniform scan sees (nearly) every vertex; a single front view with
// outliers sees only vertices near its surface points, never because of an outlier, and a
// vertex is seen exactly when some surface point lies within the radius.
TEST_F(VirtualScannerTest, SeenSurfaceVerticesAreThoseNearAScanSurfacePoint) {
  const VirtualScan dense = scan(surfaceOptions(200000));
  EXPECT_GT(dense.seenSurfaceVertices().size(), 0.99 * model_->numVertices());

  VirtualScanOptions options = depthOptions();
  options.partial = true;
  options.outlier_fraction = 0.2;
  const VirtualScan front = scan(options);
  const std::vector<int> seen = front.seenSurfaceVertices(0.01);
  EXPECT_GT(seen.size(), model_->numVertices() / 10u);  // 160x120 pixels: 17% measured
  EXPECT_LT(seen.size(), model_->numVertices() / 2u);
  std::vector<bool> is_seen(model_->numVertices(), false);
  for (int v : seen) is_seen[v] = true;
  for (int v = 0; v < model_->numVertices(); v += 7) {
    double nearest = 1e9;
    for (int i = 0; i < front.numPoints(); ++i) {
      if (front.source_faces[i] < 0) continue;  // outliers do not make a vertex seen
      nearest = std::min(nearest, (front.cloud.points.row(i) - front.surface.vertices.row(v)).norm());
    }
    EXPECT_EQ(is_seen[v], nearest < 0.01) << "vertex " << v << " nearest surface point " << nearest;
  }
}

TEST_F(VirtualScannerTest, DepthNoiseIsGaussianAlongTheRay) {
  VirtualScanOptions options = depthOptions();
  options.noise_mm = 3.0;
  const VirtualScan result = scan(options);
  ASSERT_GT(result.numPoints(), 4000);
  std::vector<Eigen::Vector3d> rays;
  for (int i = 0; i < result.numPoints(); ++i) {
    rays.push_back((result.sourcePoint(i) - result.sensor_positions.row(i).transpose()).normalized());
  }
  double largest_across = 0.0;
  EXPECT_NEAR(spreadAlong(result, rays, &largest_across), 0.003, 0.0003);
  EXPECT_LT(largest_across, 1e-9);
}

TEST_F(VirtualScannerTest, HolesRemoveThePointsWithinTheRadius) {
  VirtualScanOptions options = surfaceOptions(4000);
  const VirtualScan whole = scan(options);
  options.num_holes = 3;
  options.hole_radius = 0.08;
  const VirtualScan holed = scan(options);
  ASSERT_EQ(holed.hole_centres.rows(), 3);
  // The same samples (holes have their own random stream), minus those in a ball whose
  // normal agrees with the centre's.
  auto inHole = [&](const VirtualScan& from, int i) {
    const Eigen::RowVector3d point = from.sourcePoint(i).transpose();
    const Eigen::RowVector3d normal = faceNormal(from.surface, from.source_faces[i]).transpose();
    for (int h = 0; h < 3; ++h) {
      if ((point - holed.hole_centres.row(h)).norm() < 0.08 && normal.dot(holed.hole_normals.row(h)) > 0.0) return true;
    }
    return false;
  };
  int expected = 0;
  for (int i = 0; i < whole.numPoints(); ++i) {
    if (inHole(whole, i)) continue;
    ASSERT_LT(expected, holed.numPoints());
    EXPECT_EQ(holed.cloud.points.row(expected), whole.cloud.points.row(i));
    ++expected;
  }
  EXPECT_EQ(holed.numPoints(), expected);
  EXPECT_LT(holed.numPoints(), whole.numPoints() - 100);  // the holes removed something
  for (int i = 0; i < holed.numPoints(); ++i) EXPECT_FALSE(inHole(holed, i)) << "point " << i;
}

TEST_F(VirtualScannerTest, DeterministicForASeedAndDifferentAcrossSeeds) {
  VirtualScanOptions options = surfaceOptions(2000);
  options.noise_mm = 1.0;
  options.outlier_fraction = 0.05;
  options.num_holes = 2;
  const VirtualScan first = scan(options);
  const VirtualScan again = scan(options);
  EXPECT_EQ(first.cloud.points, again.cloud.points);
  EXPECT_EQ(first.source_faces, again.source_faces);
  EXPECT_EQ(first.source_barycentric, again.source_barycentric);
  options.seed = 2;
  const VirtualScan other = scan(options);
  ASSERT_GT(other.numPoints(), 0);
  EXPECT_NE(first.source_faces.head(100), other.source_faces.head(100));
}

TEST_F(VirtualScannerTest, RemeshHasAnotherConnectivityOnTheBody) {
  VirtualScanOptions options;
  options.mode = ScanMode::RemeshedSurface;
  options.remesh_vertices = 8000;
  const VirtualScan result = scan(options);
  const TriangleMesh remeshed = result.mesh();
  EXPECT_NE(remeshed.numVertices(), model_->numVertices());
  EXPECT_GE(remeshed.numVertices(), 8000);
  EXPECT_LE(remeshed.numVertices(), 8100);
  ASSERT_GT(remeshed.numFaces(), 15000);
  EXPECT_GE(remeshed.faces.minCoeff(), 0);
  EXPECT_LT(remeshed.faces.maxCoeff(), remeshed.numVertices());
  // Vertices lie on the body (exactly, noise-free) but never on an original vertex.
  EXPECT_LT(largestTruthError(result), 1e-9);
  const KdTree original_vertices(result.surface);
  Eigen::VectorXd squared_distances;
  original_vertices.nearestIndices(remeshed.vertices, &squared_distances);
  EXPECT_GT(std::sqrt(squared_distances.minCoeff()), 1e-6);
  // Faces stay near the body: 99% of the centroids and edge midpoints within 1 mm, all
  // within 5 mm (the chord error of flat faces on the ears: 3.5 mm here).
  const MeshClosestPoint body(result.surface);
  std::vector<double> distances;
  for (int f = 0; f < remeshed.numFaces(); ++f) {
    const Eigen::Vector3d a = remeshed.vertices.row(remeshed.faces(f, 0)).transpose();
    const Eigen::Vector3d b = remeshed.vertices.row(remeshed.faces(f, 1)).transpose();
    const Eigen::Vector3d c = remeshed.vertices.row(remeshed.faces(f, 2)).transpose();
    for (const Eigen::Vector3d& sample : {Eigen::Vector3d((a + b + c) / 3.0), Eigen::Vector3d(0.5 * (a + b)),
                                          Eigen::Vector3d(0.5 * (b + c)), Eigen::Vector3d(0.5 * (c + a))}) {
      distances.push_back(std::sqrt(body.closest(sample).squared_distance));
    }
  }
  std::sort(distances.begin(), distances.end());
  EXPECT_LT(distances[distances.size() / 2], 0.0002);
  EXPECT_LT(distances[distances.size() * 99 / 100], 0.001);
  EXPECT_LT(distances.back(), 0.005);
}

TEST_F(VirtualScannerTest, BadOptionsGiveClearErrors) {
  VirtualScanOptions options;
  options.noise_mm = -1.0;
  EXPECT_THAT(errorMessage([&] { scan(options); }), HasSubstr("noise_mm must be >= 0"));
  options = VirtualScanOptions();
  options.outlier_fraction = 1.5;
  EXPECT_THAT(errorMessage([&] { scan(options); }), HasSubstr("outlier_fraction must be in [0, 1)"));
  options = depthOptions();
  options.num_views = 0;
  EXPECT_THAT(errorMessage([&] { scan(options); }), HasSubstr("num_views must be >= 1"));
  options = VirtualScanOptions();
  options.partial = true;
  EXPECT_THAT(errorMessage([&] { scan(options); }), HasSubstr("partial (a single view) needs mode DepthViews"));
  options = VirtualScanOptions();
  options.mode = ScanMode::RemeshedSurface;
  options.outlier_fraction = 0.1;
  EXPECT_THAT(errorMessage([&] { scan(options); }), HasSubstr("0 for a remeshed surface"));
  options = depthOptions();
  options.camera_distance = 0.1;
  EXPECT_THAT(errorMessage([&] { scan(options); }), HasSubstr("inside the surface's bounding box"));
  options = surfaceOptions(100);
  options.num_holes = 5;
  options.hole_radius = 10.0;
  EXPECT_THAT(errorMessage([&] { scan(options); }), HasSubstr("removed every point"));
}

TEST_F(VirtualScannerTest, RandomPlausibleBodiesRespectPriorAndLimits) {
  const JointLimits limits = defaultJointLimits(*model_);
  std::set<double> headings;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const BodyParameters body = randomPlausibleBody(*model_, seed);
    EXPECT_TRUE(limits.contains(body.pose)) << "seed " << seed;
    EXPECT_LE(body.shape.cwiseAbs().maxCoeff(), 2.0);
    EXPECT_GT(body.shape.head(10).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(body.shape.tail(body.shape.size() - 10).cwiseAbs().maxCoeff(), 0.0);
    // The root turns about +Y only.
    EXPECT_EQ(body.pose[0], 0.0);
    EXPECT_EQ(body.pose[2], 0.0);
    headings.insert(body.pose[1]);
    EXPECT_EQ(randomPlausibleBody(*model_, seed).pose, body.pose);
  }
  EXPECT_EQ(headings.size(), 5u);
  // The pose is drawn from the default prior at pose_scale times its standard deviations:
  // the mean squared Mahalanobis distance per pose value is pose_scale^2 before the joint
  // limits clamp it (which only brings values nearer the prior's mean, inside the box).
  const GaussianPosePrior prior = defaultPosePrior(*model_);
  const int values = 3 * (model_->numJoints() - 1);
  for (double pose_scale : {0.5, 1.5}) {
    RandomBodyOptions options;
    options.pose_scale = pose_scale;
    double sum = 0.0;
    const int bodies = 40;
    for (uint64_t seed = 1; seed <= bodies; ++seed) {
      sum += prior.mahalanobisSquared(randomPlausibleBody(*model_, seed, options).pose);
    }
    const double per_value = sum / (bodies * values) / (pose_scale * pose_scale);
    std::cout << "pose_scale " << pose_scale << ": mean squared Mahalanobis distance per value " << per_value
              << " pose_scale^2\n";
    // Measured 0.998 (0.5) and 0.951 (1.5, clamped more often) over these 40 bodies (6120
    // values: the statistic's sampling error is 2%). A pose ignoring the prior's deviations,
    // its mean or pose_scale lands far outside (pose_scale alone: 4 and 0.44).
    EXPECT_GT(per_value, 0.88) << pose_scale;
    EXPECT_LT(per_value, 1.08) << pose_scale;
  }
}

}  // namespace
}  // namespace humanfit
