// preprocessScan on the default template and on virtual scans of the default body: unit
// detection, duplicate merging, small-component removal, normals, the working shape, the
// index maps and input validation.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <vector>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/core/closest_point.h"
#include "humanfit/core/error.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "humanfit/registration/loop_subdivision.h"
#include "humanfit/registration/scan_preprocessing.h"
#include "test_support/default_model_test.h"
#include "test_support/error_message.h"

namespace humanfit {
namespace {

const BodyModel& model() {
  static const BodyModel loaded = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  return loaded;
}

const TriangleMesh& reference() {
  static const TriangleMesh mesh = templateMesh(model());
  return mesh;
}

// A point-cloud scan of the rest body with 20000 points and its ground truth.
VirtualScan restCloudScan(uint64_t seed) {
  VirtualScanOptions options;
  options.mode = ScanMode::SurfaceSamples;
  options.num_points = 20000;
  options.noise_mm = 1.0;
  options.seed = seed;
  return virtualScanOfBody(model(), BodyParameters::restPose(model()), options);
}

const VirtualScan& cloudScan() {
  static const VirtualScan scan = restCloudScan(7);
  return scan;
}

TriangleMesh scaled(const TriangleMesh& mesh, double factor) {
  TriangleMesh result = mesh;
  result.vertices *= factor;
  return result;
}

// Every cleaned vertex is `scale` times its source vertex; source indices are distinct.
void expectConsistentIndexMaps(const TriangleMesh& scan, const PreparedScan& prepared) {
  ASSERT_EQ(prepared.source_index.size(), prepared.mesh.numVertices());
  std::set<int> distinct;
  for (int v = 0; v < prepared.mesh.numVertices(); ++v) {
    const int source = prepared.source_index[v];
    ASSERT_GE(source, 0);
    ASSERT_LT(source, scan.numVertices());
    distinct.insert(source);
    ASSERT_LT((prepared.mesh.vertices.row(v) - prepared.scale * scan.vertices.row(source)).norm(), 1e-12) << v;
    if (scan.hasColors()) {
      ASSERT_EQ(prepared.mesh.colors.row(v), scan.colors.row(source)) << v;
    }
  }
  EXPECT_EQ(static_cast<int>(distinct.size()), prepared.mesh.numVertices());
  ASSERT_EQ(prepared.working_to_mesh.size(), prepared.working.numVertices());
  ASSERT_EQ(prepared.working.normals.rows(), prepared.working.numVertices());
  for (int w = 0; w < prepared.working.numVertices(); ++w) {
    const int v = prepared.working_to_mesh[w];
    ASSERT_GE(v, 0);
    ASSERT_LT(v, prepared.mesh.numVertices());
    ASSERT_EQ((prepared.working.vertices.row(w) - prepared.mesh.vertices.row(v)).norm(), 0.0) << w;
  }
  for (int f = 0; f < prepared.working.numFaces(); ++f) {
    ASSERT_GE(prepared.working.faces.row(f).minCoeff(), 0);
    ASSERT_LT(prepared.working.faces.row(f).maxCoeff(), prepared.working.numVertices());
  }
}

using ScanPreprocessing = testing::DefaultModelTest;

TEST_F(ScanPreprocessing, MillimetreScanGetsTheExactUnitFactor) {
  const TriangleMesh scan = scaled(reference(), 1000.0);
  const PreparedScan prepared = preprocessScan(scan, reference());
  std::printf("%s\n", prepared.summary.oneLine().c_str());
  EXPECT_EQ(prepared.scale, 0.001);
  EXPECT_EQ(prepared.summary.scale_mode, ScaleMode::Auto);
  EXPECT_NE(prepared.summary.scale_reason.find("millimetres"), std::string::npos) << prepared.summary.scale_reason;
  EXPECT_EQ(prepared.mesh.numVertices(), reference().numVertices());
  EXPECT_EQ(prepared.mesh.numFaces(), reference().numFaces());
  EXPECT_EQ(prepared.summary.merged_duplicates, 0);
  EXPECT_EQ(prepared.summary.removed_components, 0);
  EXPECT_NEAR((prepared.mesh.vertices - reference().vertices).cwiseAbs().maxCoeff(), 0.0, 1e-12);
  expectConsistentIndexMaps(scan, prepared);
}

TEST_F(ScanPreprocessing, CentimetreAndInchScansGetTheirUnitFactors) {
  PreprocessOptions options;
  options.working_vertices = 100000;  // no decimation: only the scale matters here
  EXPECT_EQ(preprocessScan(scaled(reference(), 100.0), reference(), options).scale, 0.01);
  EXPECT_EQ(preprocessScan(scaled(reference(), 1.0 / 0.0254), reference(), options).scale, 0.0254);
  EXPECT_EQ(preprocessScan(reference(), reference(), options).scale, 1.0);
}

// A box of the given edge lengths centred at the origin, turned by `rotation`: its 8
// corners and 12 outward-wound triangles. Its largest principal extent is its longest edge.
TriangleMesh boxMesh(const Eigen::Vector3d& size, const Eigen::Matrix3d& rotation = Eigen::Matrix3d::Identity()) {
  TriangleMesh box;
  box.vertices.resize(8, 3);
  for (int v = 0; v < 8; ++v) {
    const Eigen::Vector3d corner((v & 1 ? 0.5 : -0.5) * size.x(), (v & 2 ? 0.5 : -0.5) * size.y(),
                                 (v & 4 ? 0.5 : -0.5) * size.z());
    box.vertices.row(v) = (rotation * corner).transpose();
  }
  box.faces.resize(12, 3);
  box.faces << 0, 1, 3, 0, 3, 2, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4, 2, 3, 7, 2, 7, 6, 0, 2, 6, 0, 6, 4, 1, 3, 7, 1, 7,
      5;
  for (int f = 0; f < 12; ++f) {
    const Eigen::Vector3d a = box.vertices.row(box.faces(f, 0)), b = box.vertices.row(box.faces(f, 1)),
                          c = box.vertices.row(box.faces(f, 2));
    if ((b - a).cross(c - a).dot(a + b + c) < 0) std::swap(box.faces(f, 1), box.faces(f, 2));
  }
  return box;
}

// The surface of the same box as a point cloud with outward normals: on each side the
// centres of a grid of cells about `spacing` wide (no point is shared by two sides).
TriangleMesh boxCloud(const Eigen::Vector3d& size, double spacing,
                      const Eigen::Matrix3d& rotation = Eigen::Matrix3d::Identity()) {
  std::vector<Eigen::Vector3d> points, normals;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    const int nu = std::max(1, static_cast<int>(std::round(size[u] / spacing)));
    const int nv = std::max(1, static_cast<int>(std::round(size[v] / spacing)));
    for (double side : {-1.0, 1.0}) {
      for (int i = 0; i < nu; ++i) {
        for (int j = 0; j < nv; ++j) {
          Eigen::Vector3d point, normal = Eigen::Vector3d::Zero();
          point[axis] = 0.5 * side * size[axis];
          point[u] = ((i + 0.5) / nu - 0.5) * size[u];
          point[v] = ((j + 0.5) / nv - 0.5) * size[v];
          normal[axis] = side;
          points.push_back(rotation * point);
          normals.push_back(rotation * normal);
        }
      }
    }
  }
  TriangleMesh cloud;
  cloud.vertices.resize(static_cast<int>(points.size()), 3);
  cloud.normals.resize(static_cast<int>(points.size()), 3);
  for (std::size_t i = 0; i < points.size(); ++i) {
    cloud.vertices.row(static_cast<int>(i)) = points[i].transpose();
    cloud.normals.row(static_cast<int>(i)) = normals[i].transpose();
  }
  return cloud;
}

const Eigen::Matrix3d kTurned = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, -2.0, 0.5).normalized()).toRotationMatrix();

// Surface area of a box of the given edge lengths.
double boxArea(const Eigen::Vector3d& size) {
  return 2 * (size.x() * size.y() + size.y() * size.z() + size.z() * size.x());
}

TEST_F(ScanPreprocessing, PrincipalHeightIsTheLongestEdgeOfATurnedBox) {
  EXPECT_NEAR(principalHeight(boxMesh({0.4, 1.7, 0.25}, kTurned).vertices), 1.7, 1e-12);
  EXPECT_NEAR(principalHeight(boxMesh({2.9, 0.3, 0.8}, kTurned).vertices), 2.9, 1e-12);
  // The cloud's cell centres on the long sides stop short of the ends, its end caps do not.
  EXPECT_NEAR(principalHeight(boxCloud({0.4, 1.7, 0.25}, 0.05, kTurned).vertices), 1.7, 1e-12);
  EXPECT_THROW(principalHeight(Points(0, 3)), Error);
}

TEST_F(ScanPreprocessing, AutoTakesAUnitUpToTheEdgesOfThePlausibleHeights) {
  // Plausible heights are [1.0, 2.3] m, then compact ones [0.3, 1.0) m (a deep squat, a
  // crop): a millimetre inside each edge takes the unit, a millimetre outside the whole
  // range falls back to area scaling (a mesh).
  const TriangleMesh reference_box = boxMesh({0.4, 1.7, 0.25});
  struct Case {
    double height;  // in the scan's units
    double expected_unit;
  };
  for (const Case& test : std::vector<Case>{{1.001, 1.0},
                                            {2.299, 1.0},
                                            {100.1, 0.01},
                                            {229.9, 0.01},
                                            {2299.0, 0.001},
                                            {1001.0, 0.001},
                                            {1.001 / 0.0254, 0.0254},
                                            {0.999, 1.0},
                                            {0.301, 1.0},
                                            {99.9, 0.01},
                                            {30.1, 0.01},
                                            {999.0, 0.001},
                                            {301.0, 0.001}}) {
    SCOPED_TRACE(test.height);
    const Eigen::Vector3d size(0.3 * test.height / 1.7, test.height, 0.2 * test.height / 1.7);
    const PreparedScan prepared = preprocessScan(boxMesh(size, kTurned), reference_box);
    EXPECT_EQ(prepared.summary.scale_mode, ScaleMode::Auto);
    EXPECT_EQ(prepared.scale, test.expected_unit);
    EXPECT_NEAR(prepared.summary.height, test.height * test.expected_unit, 1e-9);
  }
  for (double height : {0.299, 2.301, 230.1, 2301.0}) {
    SCOPED_TRACE(height);
    const Eigen::Vector3d size(0.3 * height / 1.7, height, 0.2 * height / 1.7);
    const PreparedScan prepared = preprocessScan(boxMesh(size, kTurned), reference_box);
    EXPECT_EQ(prepared.summary.scale_mode, ScaleMode::Area);
    EXPECT_NEAR(prepared.scale, std::sqrt(boxArea({0.4, 1.7, 0.25}) / boxArea(size)), 1e-12);
    EXPECT_THAT(prepared.summary.scale_reason, ::testing::HasSubstr("no unit gives a height in [0.30, 2.30] m"));
  }
}

TEST_F(ScanPreprocessing, ExplicitNoneAreaAndHeightScaleByTheirRules) {
  const Eigen::Vector3d reference_size(0.4, 1.7, 0.25), scan_size(1.0, 3.0, 2.0);
  const TriangleMesh reference_box = boxMesh(reference_size);
  const TriangleMesh scan = boxMesh(scan_size, kTurned);
  PreprocessOptions options;
  options.scale_mode = ScaleMode::None;
  const PreparedScan kept = preprocessScan(scaled(scan, 1000.0), reference_box, options);  // an implausible 3 km
  EXPECT_EQ(kept.summary.scale_mode, ScaleMode::None);
  EXPECT_EQ(kept.scale, 1.0);
  EXPECT_NEAR(kept.summary.height, 3000.0, 1e-9);
  EXPECT_LT((kept.mesh.vertices - 1000.0 * scan.vertices).cwiseAbs().maxCoeff(), 1e-12);
  options.scale_mode = ScaleMode::Area;
  const PreparedScan area = preprocessScan(scan, reference_box, options);  // 1.0 m would pass Auto: not asked
  EXPECT_EQ(area.summary.scale_mode, ScaleMode::Area);
  EXPECT_NEAR(area.scale, std::sqrt(boxArea(reference_size) / boxArea(scan_size)), 1e-12);
  options.scale_mode = ScaleMode::Height;
  const PreparedScan height = preprocessScan(scan, reference_box, options);
  EXPECT_EQ(height.summary.scale_mode, ScaleMode::Height);
  EXPECT_NEAR(height.scale, 1.7 / 3.0, 1e-12);
  EXPECT_NEAR(height.summary.height, 1.7, 1e-12);
  EXPECT_LT((height.mesh.vertices - (1.7 / 3.0) * scan.vertices).cwiseAbs().maxCoeff(), 1e-12);
}

TEST_F(ScanPreprocessing, ImplausibleSizeFallsBackToAreaForMeshesAndHeightForClouds) {
  const PreparedScan mesh = preprocessScan(scaled(reference(), 3.7), reference());
  EXPECT_EQ(mesh.summary.scale_mode, ScaleMode::Area);
  EXPECT_NEAR(mesh.scale, 1.0 / 3.7, 1e-9);
  // A box cloud 3.7 times the reference box: heights 6.29 m and 1.7 m.
  const TriangleMesh cloud = boxCloud(3.7 * Eigen::Vector3d(0.4, 1.7, 0.25), 3.7 * 0.05, kTurned);
  const PreparedScan points = preprocessScan(cloud, boxMesh({0.4, 1.7, 0.25}));
  EXPECT_EQ(points.summary.scale_mode, ScaleMode::Height);
  EXPECT_EQ(points.mesh.numVertices(), cloud.numVertices());
  EXPECT_NEAR(points.scale, 1.0 / 3.7, 1e-12);
  EXPECT_NEAR(points.summary.height, 1.7, 1e-9);
  EXPECT_TRUE(points.mesh.faces.rows() == 0);
}

TEST_F(ScanPreprocessing, MeshNormalsPointOutwardEvenWhenFacesWindInward) {
  PreprocessOptions options;
  options.working_vertices = 100000;  // no decimation needed here
  const PreparedScan outward = preprocessScan(reference(), reference(), options);
  EXPECT_EQ(outward.summary.normals_source, "faces");
  TriangleMesh inward = reference();
  inward.faces.col(1).swap(inward.faces.col(2));
  const PreparedScan flipped = preprocessScan(inward, reference(), options);
  EXPECT_EQ(flipped.summary.normals_source, "faces (flipped)");
  EXPECT_LT((flipped.mesh.normals - outward.mesh.normals).cwiseAbs().maxCoeff(), 1e-12);
  // The highest vertex (top of the head) has an upward normal, the lowest a downward one.
  int top = 0, bottom = 0;
  outward.mesh.vertices.col(1).maxCoeff(&top);
  outward.mesh.vertices.col(1).minCoeff(&bottom);
  EXPECT_GT(outward.mesh.normals(top, 1), 0.7);
  EXPECT_LT(outward.mesh.normals(bottom, 1), -0.7);

  // Faces wound the other way on one side (x > 0) are rewound first: the same normals.
  // (Which side is rewound depends on the first face's; the other is then flipped.)
  TriangleMesh patchwork = reference();
  for (int f = 0; f < patchwork.numFaces(); ++f) {
    if (patchwork.vertices(patchwork.faces(f, 0), 0) > 0.0) std::swap(patchwork.faces(f, 1), patchwork.faces(f, 2));
  }
  const PreparedScan rewound = preprocessScan(patchwork, reference(), options);
  EXPECT_THAT(rewound.summary.normals_source, ::testing::MatchesRegex("faces \\([0-9]+ rewound(, flipped)?\\)"));
  EXPECT_LT((rewound.mesh.normals - outward.mesh.normals).cwiseAbs().maxCoeff(), 1e-12);
}

// A vertex whose only face has no area has no normal of its own (the refinement refuses
// such normals): it takes its nearest neighbour's, and the summary counts it.
TEST_F(ScanPreprocessing, VerticesOfZeroAreaFacesBorrowANeighboursNormal) {
  TriangleMesh scan = reference();
  const int base = scan.numVertices();
  const Eigen::RowVector3d anchor = scan.vertices.row(0);
  scan.vertices.conservativeResize(base + 2, 3);
  scan.vertices.row(base) = anchor + Eigen::RowVector3d(0.001, 0, 0);      // collinear with the anchor:
  scan.vertices.row(base + 1) = anchor + Eigen::RowVector3d(0.002, 0, 0);  // the face has no area
  scan.faces.conservativeResize(scan.numFaces() + 1, 3);
  scan.faces.row(scan.numFaces() - 1) << 0, base, base + 1;
  PreprocessOptions options;
  options.working_vertices = 100000;
  const PreparedScan prepared = preprocessScan(scan, reference(), options);
  EXPECT_EQ(prepared.summary.borrowed_normals, 2);
  EXPECT_THAT(prepared.summary.oneLine(), ::testing::HasSubstr("2 borrowed from a neighbour"));
  const Eigen::VectorXd lengths = prepared.mesh.normals.rowwise().norm();
  EXPECT_LT((lengths.array() - 1.0).abs().maxCoeff(), 1e-12);
}

TEST_F(ScanPreprocessing, DuplicatesAreMergedAndFacesReindexed) {
  // A triangle soup: every face has its own three corners (3 #F vertices), some of them
  // moved by 20 micrometres (under the 0.1 mm tolerance).
  const TriangleMesh& mesh = reference();
  TriangleMesh soup;
  soup.vertices.resize(3 * mesh.numFaces(), 3);
  soup.faces.resize(mesh.numFaces(), 3);
  for (int f = 0; f < mesh.numFaces(); ++f) {
    for (int c = 0; c < 3; ++c) {
      soup.vertices.row(3 * f + c) = mesh.vertices.row(mesh.faces(f, c));
      if ((f + c) % 7 == 0) soup.vertices(3 * f + c, 0) += 2e-5;
      soup.faces(f, c) = 3 * f + c;
    }
  }
  PreprocessOptions mesh_options;
  mesh_options.working_vertices = 100000;  // no decimation needed here
  const PreparedScan prepared = preprocessScan(soup, reference(), mesh_options);
  std::printf("%s\n", prepared.summary.oneLine().c_str());
  EXPECT_EQ(prepared.summary.merged_duplicates, 3 * mesh.numFaces() - mesh.numVertices());
  EXPECT_EQ(prepared.mesh.numVertices(), mesh.numVertices());
  EXPECT_EQ(prepared.mesh.numFaces(), mesh.numFaces());
  EXPECT_EQ(prepared.summary.dropped_faces, 0);
  EXPECT_EQ(prepared.summary.removed_components, 0);  // welded into one piece again
  expectConsistentIndexMaps(soup, prepared);
  // The welded faces are the template's faces (same corners up to the 20 um moves).
  for (int f = 0; f < mesh.numFaces(); f += 97) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_LT((prepared.mesh.vertices.row(prepared.mesh.faces(f, c)) - mesh.vertices.row(mesh.faces(f, c))).norm(),
                3e-5);
    }
  }

  // A point cloud with 500 points repeated 30 micrometres away.
  const VirtualScan& scan = cloudScan();
  TriangleMesh cloud;
  cloud.vertices.resize(scan.numPoints() + 500, 3);
  cloud.vertices.topRows(scan.numPoints()) = scan.cloud.points;
  for (int i = 0; i < 500; ++i) {
    cloud.vertices.row(scan.numPoints() + i) = scan.cloud.points.row(37 * i) + Eigen::RowVector3d(0, 3e-5, 0);
  }
  PreprocessOptions options;
  options.normals.method = NormalMethod::Pca;
  const PreparedScan points = preprocessScan(cloud, reference(), options);
  EXPECT_EQ(points.summary.merged_duplicates, 500);
  EXPECT_EQ(points.mesh.numVertices(), scan.numPoints());
  expectConsistentIndexMaps(cloud, points);
}

TEST_F(ScanPreprocessing, TinyFloatingComponentsAreRemoved) {
  // The template plus an octahedron of 6 vertices half a metre in front of it.
  const TriangleMesh& mesh = reference();
  TriangleMesh scan;
  const int n = mesh.numVertices();
  scan.vertices.resize(n + 6, 3);
  scan.vertices.topRows(n) = mesh.vertices;
  const Eigen::RowVector3d centre(0.0, 1.0, 0.6);
  const double r = 0.01;
  scan.vertices.bottomRows(6) << r, 0, 0, -r, 0, 0, 0, r, 0, 0, -r, 0, 0, 0, r, 0, 0, -r;
  scan.vertices.bottomRows(6).rowwise() += centre;
  scan.faces.resize(mesh.numFaces() + 8, 3);
  scan.faces.topRows(mesh.numFaces()) = mesh.faces;
  scan.faces.bottomRows(8) << 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5;
  scan.faces.bottomRows(8).array() += n;
  scan.colors.resize(n + 6, 3);
  for (int v = 0; v < n + 6; ++v) scan.colors.row(v) << v % 256, (v / 256) % 256, 7;
  PreprocessOptions mesh_options;
  mesh_options.working_vertices = 100000;  // no decimation needed here
  const PreparedScan prepared = preprocessScan(scan, reference(), mesh_options);
  EXPECT_EQ(prepared.summary.removed_components, 1);
  EXPECT_EQ(prepared.summary.removed_component_points, 6);
  EXPECT_EQ(prepared.mesh.numVertices(), n);
  EXPECT_EQ(prepared.mesh.numFaces(), mesh.numFaces());
  EXPECT_LT(prepared.source_index.maxCoeff(), n);
  ASSERT_EQ(prepared.mesh.colors.rows(), n);
  expectConsistentIndexMaps(scan, prepared);

  // A point cloud with a blob of 60 points 40 cm beside the body.
  const VirtualScan& body = cloudScan();
  TriangleMesh cloud;
  cloud.vertices.resize(body.numPoints() + 60, 3);
  cloud.vertices.topRows(body.numPoints()) = body.cloud.points;
  for (int i = 0; i < 60; ++i) {
    cloud.vertices.row(body.numPoints() + i) =
        Eigen::RowVector3d(1.2, 1.0, 0.0) + 0.003 * Eigen::RowVector3d(i % 4, (i / 4) % 5, i / 20);
  }
  PreprocessOptions options;
  options.normals.method = NormalMethod::Pca;
  const PreparedScan points = preprocessScan(cloud, reference(), options);
  std::printf("%s\n", points.summary.oneLine().c_str());
  EXPECT_EQ(points.summary.removed_components, 1);
  EXPECT_EQ(points.summary.removed_component_points, 60);
  EXPECT_EQ(points.mesh.numVertices(), body.numPoints());
  EXPECT_LT(points.source_index.maxCoeff(), body.numPoints());
}

// Seed 4: the spanning tree alone turns every normal inward; the flux test turns them back.
class PointCloudNormals : public testing::DefaultModelTest, public ::testing::WithParamInterface<int> {};

TEST_P(PointCloudNormals, AreOutward) {
  const VirtualScan scan = restCloudScan(GetParam());
  TriangleMesh cloud;
  cloud.vertices = scan.cloud.points;
  const PreparedScan prepared = preprocessScan(cloud, reference());
  std::printf("%s\n", prepared.summary.oneLine().c_str());
  EXPECT_EQ(prepared.summary.normals_source.rfind("estimated", 0), 0u) << prepared.summary.normals_source;
  EXPECT_EQ(prepared.scale, 1.0);
  ASSERT_EQ(prepared.mesh.normals.rows(), prepared.mesh.numVertices());
  // The template's mouth cavity is an inner pocket whose sides no orientation from outside
  // gets right; most of the disagreement is there, so the rest of the body is checked too.
  const Points joint_positions = evaluateBody(model(), scan.parameters).posed_joints;
  const int head_joint = model().jointIndex("head");
  int agree = 0, outside_head = 0, agree_outside_head = 0;
  for (int v = 0; v < prepared.mesh.numVertices(); ++v) {
    const int face = scan.source_faces[prepared.source_index[v]];
    const Eigen::Vector3d a = scan.surface.vertices.row(scan.surface.faces(face, 0));
    const Eigen::Vector3d b = scan.surface.vertices.row(scan.surface.faces(face, 1));
    const Eigen::Vector3d c = scan.surface.vertices.row(scan.surface.faces(face, 2));
    const Eigen::Vector3d truth = (b - a).cross(c - a).normalized();
    const bool agrees = truth.dot(prepared.mesh.normals.row(v).transpose()) > 0;
    if (agrees) ++agree;
    int nearest_joint = 0;
    (joint_positions.rowwise() - prepared.mesh.vertices.row(v)).rowwise().squaredNorm().minCoeff(&nearest_joint);
    if (nearest_joint != head_joint) {
      ++outside_head;
      if (agrees) ++agree_outside_head;
    }
  }
  const double fraction = static_cast<double>(agree) / prepared.mesh.numVertices();
  const double fraction_outside_head = static_cast<double>(agree_outside_head) / outside_head;
  std::printf("outward normals: %.2f%% agree with the truth, %.2f%% away from the head\n", 100.0 * fraction,
              100.0 * fraction_outside_head);
  EXPECT_GT(fraction, 0.97);
  EXPECT_GT(fraction_outside_head, 0.985);
}

INSTANTIATE_TEST_SUITE_P(ScanPreprocessing, PointCloudNormals, ::testing::Values(7, 4));

// Distances from the cleaned scan's vertices to the working mesh, ascending.
std::vector<double> scanToWorkingMesh(const PreparedScan& prepared) {
  const MeshClosestPoint working(prepared.working);
  std::vector<double> distances(prepared.mesh.numVertices());
  for (int v = 0; v < prepared.mesh.numVertices(); ++v) {
    distances[v] = std::sqrt(working.closest(prepared.mesh.vertices.row(v).transpose()).squared_distance);
  }
  std::sort(distances.begin(), distances.end());
  std::printf("scan to working mesh: median %.2f mm, 99%% %.2f mm, max %.2f mm\n",
              1000 * distances[distances.size() / 2], 1000 * distances[static_cast<int>(0.99 * (distances.size() - 1))],
              1000 * distances.back());
  return distances;
}

double percentile99(const std::vector<double>& sorted) { return sorted[static_cast<int>(0.99 * (sorted.size() - 1))]; }

TEST_F(ScanPreprocessing, WorkingMeshIsDecimatedAndStaysOnTheScan) {
  const TriangleMesh& scan = reference();
  PreprocessOptions options;
  options.working_vertices = 6000;
  const PreparedScan prepared = preprocessScan(scan, reference(), options);
  std::printf("%s\n", prepared.summary.oneLine().c_str());
  EXPECT_NEAR(prepared.working.numVertices(), 6000, 60);
  EXPECT_GT(prepared.working.numFaces(), 11000);
  EXPECT_EQ(prepared.summary.working_clustered_vertices, 0);  // 13,380 vertices: under clustered_vertices
  expectConsistentIndexMaps(scan, prepared);
  // Every scan vertex is near the working surface.
  const std::vector<double> distances = scanToWorkingMesh(prepared);
  EXPECT_LT(percentile99(distances), 0.002);
  EXPECT_LT(distances.back(), 0.006);
  // Working normals are the cleaned mesh's normals at those vertices.
  for (int w = 0; w < prepared.working.numVertices(); w += 13) {
    EXPECT_EQ((prepared.working.normals.row(w) - prepared.mesh.normals.row(prepared.working_to_mesh[w])).norm(), 0.0);
  }
}

TEST_F(ScanPreprocessing, ALargeMeshIsClusteredThenDecimatedAndStaysOnTheScan) {
  // The reference subdivided once (53k vertices), clustered, then decimated to 6,000.
  const TriangleMesh scan = loopSubdivide(reference());
  PreprocessOptions options;
  const PreparedScan prepared = preprocessScan(scan, reference(), options);
  std::printf("%s\n", prepared.summary.oneLine().c_str());
  ASSERT_GT(scan.numVertices(), options.cluster_above_vertices);
  // About clustered_vertices (12,000): 14,228 measured.
  EXPECT_GT(prepared.summary.working_clustered_vertices, 9000);
  EXPECT_LT(prepared.summary.working_clustered_vertices, 15000);
  EXPECT_NEAR(prepared.working.numVertices(), 6000, 60);
  EXPECT_THAT(prepared.summary.oneLine(), ::testing::HasSubstr("clustered vertices"));
  // Regions meeting in a non-manifold way leave a few faces out: under 2% of the mesh's.
  EXPECT_GT(prepared.working.numFaces(), 11500);
  EXPECT_LT(prepared.summary.working_refused_faces, 0.02 * prepared.working.numFaces());
  expectConsistentIndexMaps(scan, prepared);
  const std::vector<double> distances = scanToWorkingMesh(prepared);
  EXPECT_LT(percentile99(distances), 0.004);
  EXPECT_LT(distances.back(), 0.01);
  // Deterministic: the same working shape again.
  const PreparedScan again = preprocessScan(scan, reference(), options);
  EXPECT_EQ(again.working_to_mesh, prepared.working_to_mesh);
  EXPECT_EQ(again.working.faces, prepared.working.faces);

  options.clustered_vertices = 5;
  EXPECT_THAT(testing::errorMessage([&] { preprocessScan(scan, reference(), options); }),
              ::testing::HasSubstr("clustered_vertices = 5 is invalid"));
  options = PreprocessOptions();
  options.cluster_above_vertices = -1;
  EXPECT_THAT(testing::errorMessage([&] { preprocessScan(scan, reference(), options); }),
              ::testing::HasSubstr("cluster_above_vertices = -1 is invalid"));
}

TEST_F(ScanPreprocessing, WorkingCloudIsAnEvenSubsample) {
  const VirtualScan& scan = cloudScan();
  TriangleMesh cloud;
  cloud.vertices = scan.cloud.points;
  PreprocessOptions options;
  options.normals.method = NormalMethod::Pca;
  options.working_vertices = 6000;
  const PreparedScan prepared = preprocessScan(cloud, reference(), options);
  EXPECT_EQ(prepared.working.numVertices(), 6000);
  EXPECT_EQ(prepared.working.numFaces(), 0);
  expectConsistentIndexMaps(cloud, prepared);
  // Farthest-point sampling covers the cloud: every point has a sample within 2 cm.
  const KdTree samples(prepared.working.vertices);
  Eigen::VectorXd squared;
  samples.nearestIndices(prepared.mesh.vertices, &squared);
  std::printf("cloud to working subsample: max %.2f mm\n", 1000 * std::sqrt(squared.maxCoeff()));
  EXPECT_LT(std::sqrt(squared.maxCoeff()), 0.02);

  // Thinned first (as a cloud of more than cluster_above_vertices points is): from about
  // clustered_vertices evenly spaced points, a cover within 2 cm (15.8 mm measured).
  options.cluster_above_vertices = 10000;
  options.clustered_vertices = 12000;
  const PreparedScan thinned = preprocessScan(cloud, reference(), options);
  std::printf("%s\n", thinned.summary.oneLine().c_str());
  EXPECT_EQ(thinned.working.numVertices(), 6000);
  EXPECT_GE(thinned.summary.working_clustered_vertices, 9000);
  EXPECT_LE(thinned.summary.working_clustered_vertices, 16000);
  EXPECT_THAT(thinned.summary.oneLine(), ::testing::HasSubstr("evenly spaced points"));
  expectConsistentIndexMaps(cloud, thinned);
  const KdTree thinned_samples(thinned.working.vertices);
  thinned_samples.nearestIndices(thinned.mesh.vertices, &squared);
  std::printf("cloud to thinned working subsample: max %.2f mm\n", 1000 * std::sqrt(squared.maxCoeff()));
  EXPECT_LT(std::sqrt(squared.maxCoeff()), 0.02);
  // Half a body (less area than the spacing's guess) still gives every sample.
  TriangleMesh half;
  std::vector<int> front;
  for (Eigen::Index i = 0; i < cloud.vertices.rows(); ++i) {
    if (cloud.vertices(i, 2) > cloud.vertices.col(2).mean()) front.push_back(static_cast<int>(i));
  }
  half.vertices.resize(static_cast<Eigen::Index>(front.size()), 3);
  for (std::size_t k = 0; k < front.size(); ++k) half.vertices.row(k) = cloud.vertices.row(front[k]);
  options.working_vertices = 5000;
  options.cluster_above_vertices = 5000;
  const PreparedScan half_thinned = preprocessScan(half, reference(), options);
  EXPECT_EQ(half_thinned.working.numVertices(), 5000);
  EXPECT_GE(half_thinned.summary.working_clustered_vertices, 7500);
  options = PreprocessOptions();
  options.normals.method = NormalMethod::Pca;

  // A scan smaller than the working size is kept as it is.
  options.working_vertices = 30000;
  const PreparedScan whole = preprocessScan(cloud, reference(), options);
  EXPECT_EQ(whole.working.numVertices(), whole.mesh.numVertices());
}

TEST_F(ScanPreprocessing, InvalidScansAreRejectedNamingTheElement) {
  using testing::errorMessage;
  EXPECT_EQ(errorMessage([] { preprocessScan(TriangleMesh(), reference()); }),
            "preprocessScan: the scan has no points");
  TriangleMesh bad = reference();
  bad.vertices(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(errorMessage([&] { preprocessScan(bad, reference()); }),
              ::testing::StartsWith("preprocessScan: scan point 3 has a non-finite coordinate ("));
  bad = reference();
  bad.faces(5, 2) = bad.numVertices();
  EXPECT_EQ(errorMessage([&] { preprocessScan(bad, reference()); }),
            "preprocessScan: scan face 5 refers to vertex " + std::to_string(bad.numVertices()) + " but there are " +
                std::to_string(bad.numVertices()) + " vertices");
  PreprocessOptions options;
  options.working_vertices = 3;
  EXPECT_EQ(errorMessage([&] { preprocessScan(reference(), reference(), options); }),
            "preprocessScan: option working_vertices = 3 is invalid; it must be >= 10");
  options = {};
  options.scale_mode = ScaleMode::Area;
  TriangleMesh cloud;
  cloud.vertices = reference().vertices;
  EXPECT_EQ(errorMessage([&] { preprocessScan(cloud, reference(), options); }),
            "preprocessScan: area scaling needs a mesh, but the scan is a point cloud (use scale mode height)");
  EXPECT_EQ(parseScaleMode("Height"), ScaleMode::Height);
  EXPECT_EQ(errorMessage([] { parseScaleMode("feet"); }),
            "unknown scale mode 'feet'; expected auto, area, height or none");
}

}  // namespace
}  // namespace humanfit
