// Loop subdivision: counts, the limit surface of an icosahedron, planar patches, errors,
// and the non-rigid refinement on a subdivided model mesh.
#include "humanfit/registration/loop_subdivision.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <set>
#include <utility>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/core/closest_point.h"
#include "humanfit/core/mesh_normals.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "humanfit/registration/nonrigid_refinement.h"
#include "test_support/default_model_test.h"
#include "test_support/error_message.h"

namespace humanfit {
namespace {

using testing::errorMessage;
using ::testing::HasSubstr;

// The unit icosahedron (12 vertices on the unit sphere, 20 outward faces).
TriangleMesh icosahedron() {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh mesh;
  mesh.vertices.resize(12, 3);
  mesh.vertices << -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, 0, 0, -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, t, 0, -1, t, 0, 1,
      -t, 0, -1, -t, 0, 1;
  mesh.vertices.rowwise().normalize();
  mesh.faces.resize(20, 3);
  mesh.faces << 0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9,
      4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1;
  return mesh;
}

int countEdges(const TriangleMesh& mesh) {
  std::set<std::pair<int, int>> edges;
  for (int f = 0; f < mesh.numFaces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.faces(f, k), b = mesh.faces(f, (k + 1) % 3);
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  }
  return static_cast<int>(edges.size());
}

// (max - min) / mean of the vertices' distances from the origin.
double radialSpread(const TriangleMesh& mesh) {
  const Eigen::VectorXd radii = mesh.vertices.rowwise().norm();
  return (radii.maxCoeff() - radii.minCoeff()) / radii.mean();
}

using LoopSubdivision = testing::DefaultModelTest;

TEST_F(LoopSubdivision, CountsFollowVPlusEAndFourF) {
  TriangleMesh mesh = icosahedron();
  for (int level = 1; level <= 3; ++level) {
    const TriangleMesh finer = loopSubdivide(mesh, 1);
    EXPECT_EQ(finer.numVertices(), mesh.numVertices() + countEdges(mesh));
    EXPECT_EQ(finer.numFaces(), 4 * mesh.numFaces());
    mesh = finer;
  }
  EXPECT_EQ(mesh.numVertices(), 642);  // 10 * 4^3 + 2
  EXPECT_EQ(mesh.numFaces(), 1280);
  const TriangleMesh at_once = loopSubdivide(icosahedron(), 3);
  EXPECT_EQ(at_once.faces, mesh.faces);
  EXPECT_LT((at_once.vertices - mesh.vertices).cwiseAbs().maxCoeff(), 1e-12);
}

// Loop's limit position of vertex v (Loop 1987; Hoppe et al. 1994, "Piecewise smooth
// surface reconstruction", appendix): (1 - n chi) v + chi sum of its n neighbours, with
// chi = 1 / (3 / (8 beta) + n) and Loop's beta(n) = (5/8 - (3/8 + cos(2 pi / n) / 4)^2) / n.
Eigen::RowVector3d limitPosition(const TriangleMesh& mesh, int v) {
  std::set<int> ring;
  for (int f = 0; f < mesh.numFaces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      if (mesh.faces(f, k) != v) continue;
      ring.insert(mesh.faces(f, (k + 1) % 3));
      ring.insert(mesh.faces(f, (k + 2) % 3));
    }
  }
  const double n = static_cast<double>(ring.size());
  const double c = 3.0 / 8.0 + std::cos(2.0 * M_PI / n) / 4.0;
  const double beta = (5.0 / 8.0 - c * c) / n;
  const double chi = 1.0 / (3.0 / (8.0 * beta) + n);
  Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
  for (const int j : ring) sum += mesh.vertices.row(j);
  return (1.0 - n * chi) * mesh.vertices.row(v) + chi * sum;
}

TEST_F(LoopSubdivision, SubdividedIcosahedronApproachesASphere) {
  const TriangleMesh base = icosahedron();
  // The limit point of an original vertex is the same whichever level it is computed from,
  // and the subdivided vertex converges to it: 0.7078 of the control radius.
  const Eigen::RowVector3d limit = limitPosition(base, 0);
  EXPECT_NEAR(limit.norm(), 0.7078, 1e-4);
  std::cout << "radial spread:";
  double previous_gap = (base.vertices.row(0) - limit).norm();
  for (int level = 1; level <= 4; ++level) {
    const TriangleMesh mesh = loopSubdivide(base, level);
    EXPECT_LT((limitPosition(mesh, 0) - limit).norm(), 1e-12) << "level " << level;
    const double gap = (mesh.vertices.row(0) - limit).norm();
    EXPECT_LT(gap, 0.6 * previous_gap) << "level " << level;
    previous_gap = gap;
    const double spread = radialSpread(mesh);
    std::cout << " " << spread;
    EXPECT_LT(spread, 0.015) << "level " << level;
    // Outward normals: every face normal points away from the centre.
    const Points normals = faceNormals(mesh.vertices, mesh.faces);
    for (int f = 0; f < mesh.numFaces(); ++f) {
      const Eigen::RowVector3d centre = (mesh.vertices.row(mesh.faces(f, 0)) + mesh.vertices.row(mesh.faces(f, 1)) +
                                         mesh.vertices.row(mesh.faces(f, 2))) /
                                        3.0;
      ASSERT_GT(normals.row(f).dot(centre.normalized()), 0.9) << "face " << f << " at level " << level;
    }
  }
  std::cout << "\n";
  // Four levels: every vertex within 1.5% of the limit sphere's radius (measured 1.1% spread).
  const Eigen::VectorXd radii = loopSubdivide(base, 4).vertices.rowwise().norm();
  EXPECT_GT(radii.minCoeff(), 0.985 * limit.norm());
  EXPECT_LT(radii.maxCoeff(), 1.015 * limit.norm());
}

TEST_F(LoopSubdivision, KeepsAPlaneFlatAndOriginalVerticesFirst) {
  // A 4 x 4 grid of squares in the plane z = 0.
  TriangleMesh grid;
  const int n = 5;
  grid.vertices.resize(n * n, 3);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) grid.vertices.row(i * n + j) << j, i, 0.0;
  }
  grid.faces.resize(2 * (n - 1) * (n - 1), 3);
  int f = 0;
  for (int i = 0; i + 1 < n; ++i) {
    for (int j = 0; j + 1 < n; ++j) {
      const int a = i * n + j;
      grid.faces.row(f++) << a, a + 1, a + n + 1;
      grid.faces.row(f++) << a, a + n + 1, a + n;
    }
  }
  const TriangleMesh fine = loopSubdivide(grid, 2);
  EXPECT_EQ(fine.numFaces(), 16 * grid.numFaces());
  EXPECT_LT(fine.vertices.col(2).cwiseAbs().maxCoeff(), 1e-12);
  // The centre vertex (12) is regular and interior: Loop's smoothing of a regular planar
  // grid leaves it where it is.
  EXPECT_LT((fine.vertices.row(12) - grid.vertices.row(12)).norm(), 1e-12);
  ASSERT_EQ(fine.normals.rows(), fine.numVertices());
  EXPECT_NEAR(fine.normals(12, 2), 1.0, 1e-12);
}

TEST_F(LoopSubdivision, ZeroLevelsCopiesTheMesh) {
  const TriangleMesh mesh = loopSubdivide(icosahedron(), 0);
  EXPECT_EQ(mesh.vertices, icosahedron().vertices);
  EXPECT_EQ(mesh.faces, icosahedron().faces);
}

TEST_F(LoopSubdivision, RejectsInvalidMeshes) {
  EXPECT_THAT(errorMessage([] { loopSubdivide(icosahedron(), -1); }), HasSubstr("levels must be >= 0, got -1"));
  EXPECT_THAT(errorMessage([] { loopSubdivide(TriangleMesh{}); }), HasSubstr("needs at least 3 vertices, it has 0"));
  TriangleMesh bad = icosahedron();
  bad.faces(4, 2) = 12;
  EXPECT_THAT(errorMessage([&] { loopSubdivide(bad); }),
              HasSubstr("face 4 refers to vertex 12 but there are 12 vertices"));
  bad = icosahedron();
  bad.faces(3, 1) = bad.faces(3, 0);
  EXPECT_THAT(errorMessage([&] { loopSubdivide(bad); }), HasSubstr("face 3 repeats a corner"));
  bad = icosahedron();
  bad.vertices(5, 1) = std::nan("");
  EXPECT_THAT(errorMessage([&] { loopSubdivide(bad); }), HasSubstr("vertex 5 has a non-finite coordinate"));
  // Three triangles on one edge (0, 1): not a manifold.
  TriangleMesh fan;
  fan.vertices.resize(5, 3);
  fan.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1;
  fan.faces.resize(3, 3);
  fan.faces << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  EXPECT_THAT(errorMessage([&] { loopSubdivide(fan); }), HasSubstr("face 2 makes the mesh non-manifold"));
}

// The refinement on a once-subdivided model mesh (4 times the faces) against a 2 mm-noise
// point cloud (20k points; 3 rounds of 3 iterations to keep the test short). Measured: the
// subdivided start's vertices are a mean 2.9 mm from the true surface, the refined ones 0.8 mm.
TEST_F(LoopSubdivision, RefinementWorksOnASubdividedStart) {
  const BodyModel model = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  const BodyParameters truth_parameters = randomPlausibleBody(model, 21);
  const TriangleMesh truth = posedMesh(model, truth_parameters);
  BodyParameters start_parameters = truth_parameters;
  start_parameters.shape = Eigen::VectorXd::Zero(model.numShapeComponents());
  for (int k = 0; k < std::min<int>(truth_parameters.shape.size(), model.numShapeComponents()); ++k) {
    start_parameters.shape[k] = truth_parameters.shape[k];
  }
  start_parameters.shape[0] += 0.08;
  start_parameters.shape[1] -= 0.08;
  const TriangleMesh start = loopSubdivide(posedMesh(model, start_parameters), 1);
  EXPECT_EQ(start.numVertices(), model.numVertices() + countEdges(posedMesh(model, start_parameters)));

  VirtualScanOptions scan_options;
  scan_options.num_points = 20000;
  scan_options.noise_mm = 2.0;
  scan_options.include_normals = true;
  scan_options.seed = 5;
  const PointCloud scan = virtualScanOfBody(model, truth_parameters, scan_options).cloud;

  const MeshClosestPoint truth_surface(truth);
  auto meanDistanceMm = [&](const Points& vertices) {
    std::vector<SurfacePoint> closest;
    truth_surface.closestAll(vertices, closest);
    double sum = 0.0;
    for (const SurfacePoint& point : closest) sum += std::sqrt(point.squared_distance);
    return 1000.0 * sum / static_cast<double>(closest.size());
  };
  NonrigidOptions options;
  options.rounds = 3;
  options.iterations_per_round = 3;
  const NonrigidResult result = refineNonrigid(start, scan, options);
  const double before = meanDistanceMm(start.vertices), after = meanDistanceMm(result.mesh.vertices);
  std::cout << result.summary() << "\nsubdivided start: " << before << " mm from the true surface, refined " << after
            << " mm\n";
  EXPECT_GT(before, 2.0);
  EXPECT_LT(after, 1.2);
  const Points normals_before = faceNormals(start.vertices, start.faces);
  const Points normals_after = faceNormals(result.mesh.vertices, start.faces);
  int flipped = 0;
  for (int f = 0; f < start.numFaces(); ++f) flipped += normals_before.row(f).dot(normals_after.row(f)) <= 0.0 ? 1 : 0;
  EXPECT_LT(flipped, 0.005 * start.numFaces());
}

}  // namespace
}  // namespace humanfit
