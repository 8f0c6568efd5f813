// Non-rigid refinement against simulated scans of a known body: the refined mesh must get
// much closer to the truth than the start, without flipping faces, and the regularisers and
// weights must behave as documented.
#include "humanfit/registration/nonrigid_refinement.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <ctime>
#include <iostream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/core/mesh_normals.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "humanfit/registration/loop_subdivision.h"
#include "test_support/default_model_test.h"
#include "test_support/error_message.h"

namespace humanfit {
namespace {

using testing::errorMessage;
using ::testing::HasSubstr;

const BodyModel& defaultModel() {
  static const BodyModel model = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  return model;
}

// The truth body A, a start mesh of the same pose with another shape, and scans of A.
struct Scenario {
  BodyParameters truth_parameters;
  TriangleMesh truth;          // A
  TriangleMesh start;          // A's pose, betas moved
  PointCloud remeshed_scan;    // RemeshedSurface, 8000 vertices, 2 mm noise, normals of the scan mesh
  TriangleMesh remeshed_mesh;  // the same scan as a mesh, without normals
  PointCloud sampled_scan;     // SurfaceSamples, 2 mm noise, true normals
};

const Scenario& scenario() {
  static const Scenario s = [] {
    const BodyModel& model = defaultModel();
    Scenario result;
    result.truth_parameters = randomPlausibleBody(model, 7);
    result.truth = posedMesh(model, result.truth_parameters);
    // The start: the same pose, the first four betas moved by 0.08 standard deviations
    // (a fit that got the shape slightly wrong: about 8.5 mm mean vertex error).
    BodyParameters start = result.truth_parameters;
    start.shape = Eigen::VectorXd::Zero(model.numShapeComponents());
    for (int k = 0; k < std::min<int>(result.truth_parameters.shape.size(), model.numShapeComponents()); ++k) {
      start.shape[k] = result.truth_parameters.shape[k];
    }
    const double offsets[] = {0.08, -0.08, 0.08, -0.08};
    for (int k = 0; k < 4 && k < start.shape.size(); ++k) start.shape[k] += offsets[k];
    result.start = posedMesh(model, start);

    VirtualScanOptions remesh;
    remesh.mode = ScanMode::RemeshedSurface;
    remesh.remesh_vertices = 8000;
    remesh.noise_mm = 2.0;
    remesh.seed = 11;
    const VirtualScan remeshed = virtualScanOfBody(model, result.truth_parameters, remesh);
    result.remeshed_scan.points = remeshed.cloud.points;
    result.remeshed_scan.normals = vertexNormals(remeshed.cloud.points, remeshed.faces);
    result.remeshed_mesh.vertices = remeshed.cloud.points;
    result.remeshed_mesh.faces = remeshed.faces;

    VirtualScanOptions samples;
    samples.mode = ScanMode::SurfaceSamples;
    samples.num_points = 50000;
    samples.noise_mm = 2.0;
    samples.include_normals = true;
    samples.seed = 12;
    result.sampled_scan = virtualScanOfBody(model, result.truth_parameters, samples).cloud;
    return result;
  }();
  return s;
}

double cpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

double meanVertexErrorMm(const Points& vertices, const Points& truth) {
  return 1000.0 * (vertices - truth).rowwise().norm().mean();
}

// Share of faces whose normal turned by less than 90 degrees from the start's.
double unflippedFaceShare(const TriangleMesh& start, const Points& vertices) {
  const Points before = faceNormals(start.vertices, start.faces), after = faceNormals(vertices, start.faces);
  int kept = 0;
  for (int f = 0; f < start.numFaces(); ++f) kept += before.row(f).dot(after.row(f)) > 0.0 ? 1 : 0;
  return static_cast<double>(kept) / start.numFaces();
}

// Mean displacement of the vertices from the start, millimetres.
double meanDisplacementMm(const TriangleMesh& start, const Points& vertices) {
  return meanVertexErrorMm(vertices, start.vertices);
}

// Measured (default options): start 8.46 mm, refined 1.45 mm, no face flipped, 2.7 s CPU.
using NonrigidRefinement = testing::DefaultModelTest;

TEST_F(NonrigidRefinement, PointCloudScanBringsTheMeshToTheTruth) {
  const Scenario& s = scenario();
  const double start_error = meanVertexErrorMm(s.start.vertices, s.truth.vertices);
  const double cpu = cpuSeconds();
  const NonrigidResult result = refineNonrigid(s.start, s.sampled_scan);
  const double error = meanVertexErrorMm(result.mesh.vertices, s.truth.vertices);
  std::cout << result.summary() << "\nstart error " << start_error << " mm, refined " << error << " mm, cpu "
            << cpuSeconds() - cpu << " s\n";
  EXPECT_GT(start_error, 7.5);
  EXPECT_LT(error, 2.5);
  EXPECT_GT(unflippedFaceShare(s.start, result.mesh.vertices), 0.995);
  ASSERT_EQ(result.rounds.size(), 8u);
  // The scan is a mean 3.1 mm from the start's surface (the start's vertices are 3.6 mm off
  // along the normals, 8.5 mm in all), 1.6 mm from the refined one.
  EXPECT_GT(result.rounds.front().mean_scan_to_model_distance, 0.0028);
  EXPECT_LT(result.final_mean_scan_to_model_distance, 0.6 * result.rounds.front().mean_scan_to_model_distance);
  // 2 mm Gaussian noise along the normal: a mean absolute distance of 1.6 mm is the floor.
  EXPECT_LT(result.final_mean_scan_to_model_distance, 0.0020);
  EXPECT_GT(result.final_mean_scan_to_model_distance, 0.0012);
  EXPECT_EQ(result.mesh.faces, s.start.faces);
  ASSERT_EQ(result.mesh.normals.rows(), s.start.numVertices());
}

// Measured: start 8.46 mm, refined 1.15 mm, no face flipped, 1.8 s CPU.
TEST_F(NonrigidRefinement, RemeshedScanBringsTheMeshToTheTruth) {
  const Scenario& s = scenario();
  const double start_error = meanVertexErrorMm(s.start.vertices, s.truth.vertices);
  const NonrigidResult result = refineNonrigid(s.start, s.remeshed_scan);
  const double error = meanVertexErrorMm(result.mesh.vertices, s.truth.vertices);
  std::cout << result.summary() << "\nstart error " << start_error << " mm, refined " << error << " mm\n";
  EXPECT_LT(error, 2.0);
  EXPECT_GT(unflippedFaceShare(s.start, result.mesh.vertices), 0.995);
}

// Four depth views (the body's sides seen obliquely, the top of the head and the soles
// unseen), six holes and 1% outliers: the robust losses and normal test keep the outliers
// out, the regularisers carry the mesh across the holes. Measured: 8.46 mm to 1.36 mm.
TEST_F(NonrigidRefinement, DepthScanWithHolesAndOutliers) {
  const Scenario& s = scenario();
  VirtualScanOptions depth;
  depth.mode = ScanMode::DepthViews;
  depth.noise_mm = 2.0;
  depth.include_normals = true;
  depth.num_holes = 6;
  depth.outlier_fraction = 0.01;
  depth.seed = 13;
  const PointCloud scan = virtualScanOfBody(defaultModel(), s.truth_parameters, depth).cloud;
  const NonrigidResult result = refineNonrigid(s.start, scan);
  const double error = meanVertexErrorMm(result.mesh.vertices, s.truth.vertices);
  std::cout << scan.numPoints() << " depth points: refined " << error << " mm\n";
  EXPECT_LT(error, 2.5);
  EXPECT_GT(unflippedFaceShare(s.start, result.mesh.vertices), 0.995);
}

// The remeshed scan as a mesh: model vertices pair with the closest points of its faces.
// Measured: 8.46 mm to 1.30 mm (1.15 mm with its vertices only: the flat faces of the 2 mm
// noise scan are no better targets than its vertices here).
TEST_F(NonrigidRefinement, ScanMeshPairsModelVerticesWithItsSurface) {
  const Scenario& s = scenario();
  const NonrigidResult result = refineNonrigid(s.start, s.remeshed_mesh);
  const double error = meanVertexErrorMm(result.mesh.vertices, s.truth.vertices);
  std::cout << "scan mesh: refined " << error << " mm\n";
  EXPECT_LT(error, 1.8);
  EXPECT_GT(unflippedFaceShare(s.start, result.mesh.vertices), 0.995);
  // Inward normals given with the mesh turn its faces inward: the normal test drops nearly
  // every pair (the few left are in folds: mouth, ears, between fingers).
  TriangleMesh inward = s.remeshed_mesh;
  inward.normals = -vertexNormals(inward.vertices, inward.faces);
  NonrigidOptions options;
  options.rounds = 1;
  options.iterations_per_round = 1;
  const NonrigidResult none = refineNonrigid(s.start, inward, options);
  const NonrigidResult outward = refineNonrigid(s.start, s.remeshed_mesh, options);
  std::cout << "pairs with inward normals " << none.rounds[0].scan_to_model_pairs << " / "
            << none.rounds[0].model_to_scan_pairs << ", outward " << outward.rounds[0].scan_to_model_pairs << " / "
            << outward.rounds[0].model_to_scan_pairs << "\n";
  EXPECT_LT(none.rounds[0].scan_to_model_pairs, 0.05 * outward.rounds[0].scan_to_model_pairs);
  EXPECT_LT(none.rounds[0].model_to_scan_pairs, 0.1 * outward.rounds[0].model_to_scan_pairs);
}

TEST_F(NonrigidRefinement, HugeRegularisersKeepTheStartShape) {
  const Scenario& s = scenario();
  NonrigidOptions options;
  options.rounds = 3;
  options.iterations_per_round = 3;
  options.arap_weight = options.laplacian_weight = options.edge_weight = 1e8;
  const NonrigidResult stiff = refineNonrigid(s.start, s.remeshed_scan, options);
  // The Laplacian of the displacements allows a translation only (ARAP and edges allow any
  // rigid motion): the mesh moves as a whole by the data's mean pull, keeps its shape.
  const Eigen::RowVector3d translation = (stiff.mesh.vertices - s.start.vertices).colwise().mean();
  const Points untranslated = stiff.mesh.vertices.rowwise() - translation;
  const double moved = meanDisplacementMm(s.start, untranslated);
  const double free_moved = meanDisplacementMm(s.start, refineNonrigid(s.start, s.remeshed_scan).mesh.vertices);
  std::cout << "huge regularisers: translation " << 1000.0 * translation.norm() << " mm, then " << moved
            << " mm; default weights: " << free_moved << " mm\n";
  EXPECT_LT(moved, 0.05);
  EXPECT_GT(free_moved, 5.0);
  EXPECT_LT(translation.norm(), 0.01);
  double worst_edge_change = 0.0;
  for (int f = 0; f < s.start.numFaces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = s.start.faces(f, k), b = s.start.faces(f, (k + 1) % 3);
      const double before = (s.start.vertices.row(a) - s.start.vertices.row(b)).norm();
      const double after = (stiff.mesh.vertices.row(a) - stiff.mesh.vertices.row(b)).norm();
      worst_edge_change = std::max(worst_edge_change, std::abs(after - before));
    }
  }
  EXPECT_LT(worst_edge_change, 1e-5);
}

TEST_F(NonrigidRefinement, ZeroDataWeightsMoveNothing) {
  const Scenario& s = scenario();
  NonrigidOptions options;
  options.rounds = 2;
  options.iterations_per_round = 2;
  options.scan_to_model.weight = 0.0;
  options.model_to_scan.weight = 0.0;
  const NonrigidResult result = refineNonrigid(s.start, s.remeshed_scan, options);
  EXPECT_LT((result.mesh.vertices - s.start.vertices).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(result.rounds[0].scan_to_model_pairs, 0);
  EXPECT_EQ(result.rounds[0].model_to_scan_pairs, 0);
  EXPECT_NEAR(result.rounds[0].cost, 0.0, 1e-15);
}

TEST_F(NonrigidRefinement, ScheduleRelaxesTheRegularisersAndReportsProgress) {
  const Scenario& s = scenario();
  NonrigidOptions options;
  options.rounds = 3;
  options.iterations_per_round = 1;
  options.stiffness_start = 9.0;
  std::vector<double> fractions;
  const NonrigidResult result =
      refineNonrigid(s.start, s.remeshed_scan, options, [&](const std::string& stage, double f) {
        EXPECT_EQ(stage, "non-rigid refinement");
        fractions.push_back(f);
      });
  ASSERT_EQ(result.rounds.size(), 3u);
  EXPECT_DOUBLE_EQ(result.rounds[0].regularizer_scale, 9.0);
  EXPECT_DOUBLE_EQ(result.rounds[1].regularizer_scale, 3.0);
  EXPECT_DOUBLE_EQ(result.rounds[2].regularizer_scale, 1.0);
  EXPECT_EQ(fractions, (std::vector<double>{0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0}));
  EXPECT_GT(result.rounds[0].scan_to_model_pairs, 0.9 * s.remeshed_scan.numPoints());
  EXPECT_GT(result.rounds[0].model_to_scan_pairs, 0.5 * s.start.numVertices());
  for (const NonrigidRoundReport& round : result.rounds) {
    EXPECT_NEAR(round.cost, round.data_cost + round.regularizer_cost, 1e-15);
    EXPECT_GT(round.regularizer_cost, 0.0);
  }
  EXPECT_THAT(result.summary(), HasSubstr("round 3: cost"));
  EXPECT_THAT(result.summary(), HasSubstr("non-rigid refinement: 3 rounds"));
}

// A small problem for the validation tests: a tetrahedron and four points with normals.
TriangleMesh tetrahedron() {
  TriangleMesh mesh;
  mesh.vertices.resize(4, 3);
  mesh.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  mesh.faces.resize(4, 3);
  mesh.faces << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  return mesh;
}

PointCloud tetrahedronScan() {
  PointCloud scan;
  scan.points = tetrahedron().vertices;
  scan.normals = scan.points;
  scan.normals.row(0) << -1, -1, -1;
  return scan;
}

// The tetrahedron moved by 5.4 mm, which the refinement has to undo (a translation: the
// regularisers, relative to the start's shape, do not resist it).
TriangleMesh displacedTetrahedron() {
  TriangleMesh mesh = tetrahedron();
  mesh.vertices.rowwise() += Eigen::RowVector3d(0.003, -0.002, 0.004);
  return mesh;
}

TEST_F(NonrigidRefinement, RefinesADisplacedTetrahedronOntoTheScan) {
  const TriangleMesh start = displacedTetrahedron();
  ASSERT_GT((start.vertices - tetrahedron().vertices).rowwise().norm().minCoeff(), 0.005);
  const NonrigidResult result = refineNonrigid(start, tetrahedronScan());
  // Measured 0.011 mm left of the 5.4 mm (the proximal term slows the last rounds); 0.05 mm
  // leaves room for compiler differences.
  EXPECT_LT((result.mesh.vertices - tetrahedron().vertices).rowwise().norm().maxCoeff(), 5e-5);
}

TEST_F(NonrigidRefinement, RejectsInvalidInputs) {
  const TriangleMesh mesh = tetrahedron();
  const PointCloud scan = tetrahedronScan();
  EXPECT_THAT(errorMessage([&] { refineNonrigid(TriangleMesh{}, scan); }),
              HasSubstr("the start mesh needs at least 3 vertices, it has 0"));
  TriangleMesh no_faces = mesh;
  no_faces.faces.resize(0, 3);
  EXPECT_THAT(errorMessage([&] { refineNonrigid(no_faces, scan); }), HasSubstr("the start mesh has no faces"));
  TriangleMesh bad_index = mesh;
  bad_index.faces(2, 1) = 4;
  EXPECT_THAT(errorMessage([&] { refineNonrigid(bad_index, scan); }),
              HasSubstr("start mesh face 2 refers to vertex 4 but there are 4 vertices"));
  TriangleMesh nan_vertex = mesh;
  nan_vertex.vertices(3, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(errorMessage([&] { refineNonrigid(nan_vertex, scan); }),
              HasSubstr("start mesh vertex 3 has a non-finite coordinate"));
  EXPECT_THAT(errorMessage([&] { refineNonrigid(mesh, PointCloud{}); }), HasSubstr("the scan has no points"));
  PointCloud no_normals = scan;
  no_normals.normals.resize(0, 3);
  EXPECT_THAT(errorMessage([&] { refineNonrigid(mesh, no_normals); }), HasSubstr("the scan has no normals"));
  PointCloud few_normals = scan;
  few_normals.normals.conservativeResize(3, 3);
  EXPECT_THAT(errorMessage([&] { refineNonrigid(mesh, few_normals); }),
              HasSubstr("the scan has 3 normals for 4 points"));
  PointCloud zero_normal = scan;
  zero_normal.normals.row(1).setZero();
  EXPECT_THAT(errorMessage([&] { refineNonrigid(mesh, zero_normal); }),
              HasSubstr("scan normal 1 is not a finite non-zero vector"));
  PointCloud nan_point = scan;
  nan_point.points(2, 2) = std::numeric_limits<double>::infinity();
  EXPECT_THAT(errorMessage([&] { refineNonrigid(mesh, nan_point); }),
              HasSubstr("scan point 2 has a non-finite coordinate"));
}

TEST_F(NonrigidRefinement, RejectsInvalidScanMeshes) {
  const TriangleMesh mesh = tetrahedron();
  TriangleMesh scan = tetrahedron();
  scan.faces(1, 2) = 7;
  EXPECT_THAT(errorMessage([&] { refineNonrigid(mesh, scan); }),
              HasSubstr("scan mesh face 1 refers to vertex 7 but there are 4 vertices"));
  scan = tetrahedron();
  scan.faces.resize(0, 3);
  EXPECT_THAT(errorMessage([&] { refineNonrigid(mesh, scan); }), HasSubstr("the scan mesh has no faces"));
  scan = tetrahedron();
  scan.vertices.conservativeResize(5, 3);
  scan.vertices.row(4) << 2, 2, 2;
  EXPECT_THAT(errorMessage([&] { refineNonrigid(mesh, scan); }),
              HasSubstr("scan mesh vertex 4 is in no face of non-zero area"));
  // A valid scan mesh: the displaced start is moved onto it (measured 0.11 mm left of the
  // 5.4 mm: the closest points of the faces pull less firmly than the cloud's normals).
  const NonrigidResult result = refineNonrigid(displacedTetrahedron(), tetrahedron());
  EXPECT_LT((result.mesh.vertices - mesh.vertices).rowwise().norm().maxCoeff(), 3e-4);
}

TEST_F(NonrigidRefinement, RejectsInvalidOptions) {
  const TriangleMesh mesh = tetrahedron();
  const PointCloud scan = tetrahedronScan();
  auto message = [&](const std::function<void(NonrigidOptions&)>& change) {
    NonrigidOptions options;
    change(options);
    return errorMessage([&] { refineNonrigid(mesh, scan, options); });
  };
  EXPECT_THAT(message([](NonrigidOptions& o) { o.rounds = 0; }), HasSubstr("option rounds must be >= 1, got 0"));
  EXPECT_THAT(message([](NonrigidOptions& o) { o.iterations_per_round = -2; }),
              HasSubstr("option iterations_per_round must be >= 1, got -2"));
  EXPECT_THAT(message([](NonrigidOptions& o) { o.model_to_scan.sigma = 0.0; }),
              HasSubstr("option model_to_scan.sigma must be a positive number of metres, got 0"));
  EXPECT_THAT(message([](NonrigidOptions& o) { o.model_to_scan.weight = -1.0; }),
              HasSubstr("option model_to_scan.weight must be finite and >= 0, got -1"));
  EXPECT_THAT(message([](NonrigidOptions& o) { o.normal_threshold_degrees = 200.0; }),
              HasSubstr("option normal_threshold_degrees must be in (0, 180], got 200"));
  EXPECT_THAT(message([](NonrigidOptions& o) { o.arap_weight = std::numeric_limits<double>::quiet_NaN(); }),
              HasSubstr("option arap_weight must be finite and >= 0, got nan"));
  EXPECT_THAT(message([](NonrigidOptions& o) { o.stiffness_start = 0.5; }),
              HasSubstr("option stiffness_start must be finite and >= 1, got 0.5"));
  EXPECT_THAT(message([](NonrigidOptions& o) { o.num_threads = 0; }),
              HasSubstr("option num_threads must be >= 1, got 0"));
  EXPECT_THAT(
      message([](NonrigidOptions& o) { o.arap_weight = o.laplacian_weight = o.edge_weight = o.proximal_weight = 0.0; }),
      HasSubstr("give proximal_weight > 0 at least"));
}

}  // namespace
}  // namespace humanfit
