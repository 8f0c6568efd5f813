// findExtremities on the default template and on virtual scans of a posed random body (a
// remeshed surface and a point cloud): each extremity near the model joint it stands for.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <string>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "humanfit/registration/extremities.h"
#include "test_support/default_model_test.h"
#include "test_support/error_message.h"
#include "test_support/random_points.h"

namespace humanfit {
namespace {

// Distances from each extremity to what it stands for (metres). Measured on the template,
// a remeshed and a point-cloud scan of a posed body: the top of the head 21-33 mm, the
// fingertip from the last middle-finger joint 24-25 mm on the meshes and 58 mm on the
// cloud (whose sparse fingers end nearer the palm or beside the tip), the toe tip from
// the ball of the foot 67-73 mm (the ball joint lies behind the toes). Each bound leaves
// about 1.5 times the measured worst case, or 10 mm, for compiler and sampling differences.
constexpr double kHeadTopTolerance = 0.045;
constexpr double kMeshHandTolerance = 0.035;
constexpr double kCloudHandTolerance = 0.075;
constexpr double kFootTolerance = 0.085;

const BodyModel& model() {
  static const BodyModel loaded = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  return loaded;
}

// The joints the extremities stand for: the head, the last joint of the middle finger
// (nearest the fingertip) and the ball of the foot, [left, right]. The head joint sits at
// the base of the skull, about 15 cm below the top of the head, where a surface extremity
// lies; so the head is checked against the top of the head (the template's highest rest
// vertex, carried along by the pose), and against the head joint with that offset allowed.
constexpr double kHeadJointTolerance = 0.20;  // metres (measured 143-149 mm)

int headTopVertex() {
  int top = 0;
  model().template_vertices.col(1).maxCoeff(&top);
  return top;
}

struct ExtremityJoints {
  int head = -1;
  std::array<int, 2> hands{-1, -1};
  std::array<int, 2> feet{-1, -1};
};

const ExtremityJoints& joints() {
  static const ExtremityJoints found = [] {
    ExtremityJoints j;
    j.head = model().jointIndex("head");
    j.hands = {model().jointIndex("middle_03_l"), model().jointIndex("middle_03_r")};
    j.feet = {model().jointIndex("ball_l"), model().jointIndex("ball_r")};
    std::printf("extremity joints: %s, %s / %s, %s / %s\n", model().joint_names[j.head].c_str(),
                model().joint_names[j.hands[0]].c_str(), model().joint_names[j.hands[1]].c_str(),
                model().joint_names[j.feet[0]].c_str(), model().joint_names[j.feet[1]].c_str());
    return j;
  }();
  return found;
}

double distance(const Points& vertices, int vertex, const Points& joint_positions, int joint) {
  return (vertices.row(vertex) - joint_positions.row(joint)).norm();
}

// The larger of the two distances when the pair is matched to the joint pair the better
// way round (hands and feet come unordered).
double pairDistance(const Points& vertices, const std::array<int, 2>& pair, const Points& joint_positions,
                    const std::array<int, 2>& joint_pair) {
  const double straight = std::max(distance(vertices, pair[0], joint_positions, joint_pair[0]),
                                   distance(vertices, pair[1], joint_positions, joint_pair[1]));
  const double crossed = std::max(distance(vertices, pair[0], joint_positions, joint_pair[1]),
                                  distance(vertices, pair[1], joint_positions, joint_pair[0]));
  return std::min(straight, crossed);
}

// surface: the posed model mesh (the model's topology), for the top of the head.
void expectNearJoints(const char* what, const Points& vertices, const Extremities& found, const Points& joint_positions,
                      const Points& surface, double hand_tolerance) {
  const double head_top = (vertices.row(found.head) - surface.row(headTopVertex())).norm();
  const double head = distance(vertices, found.head, joint_positions, joints().head);
  const double hands = pairDistance(vertices, found.hands, joint_positions, joints().hands);
  const double feet = pairDistance(vertices, found.feet, joint_positions, joints().feet);
  std::printf(
      "%s: head %.1f mm from the head top (%.1f mm from the head joint), hands %.1f mm, feet %.1f mm from "
      "their joints\n",
      what, 1000 * head_top, 1000 * head, 1000 * hands, 1000 * feet);
  EXPECT_LT(head_top, kHeadTopTolerance) << what;
  EXPECT_LT(head, kHeadJointTolerance) << what;
  EXPECT_LT(hands, hand_tolerance) << what;
  EXPECT_LT(feet, kFootTolerance) << what;
}

TEST(Extremities, DefaultTemplateExtremitiesAreLabelledAndOrdered) {
  HUMANFIT_SKIP_WITHOUT_DEFAULT_MODEL();
  const TriangleMesh mesh = templateMesh(model());
  const ExtremityResult result = findExtremitiesWithDetails(mesh);
  EXPECT_EQ(result.component_vertices, mesh.numVertices());
  const Extremities ordered = orderLeftRight(result.extremities, mesh.vertices);
  const Points rest_joints = evaluateBody(model(), BodyParameters::restPose(model())).posed_joints;
  // Ordered [left, right]: each one near its own side's joint.
  const double head_top = (mesh.vertices.row(ordered.head) - mesh.vertices.row(headTopVertex())).norm();
  const double head = distance(mesh.vertices, ordered.head, rest_joints, joints().head);
  std::array<double, 4> limbs{};
  for (int side = 0; side < 2; ++side) {
    limbs[side] = distance(mesh.vertices, ordered.hands[side], rest_joints, joints().hands[side]);
    limbs[2 + side] = distance(mesh.vertices, ordered.feet[side], rest_joints, joints().feet[side]);
  }
  std::printf(
      "template: head %.1f mm from the head top (%.1f mm from the head joint), hands %.1f / %.1f mm, "
      "feet %.1f / %.1f mm from their joints\n",
      1000 * head_top, 1000 * head, 1000 * limbs[0], 1000 * limbs[1], 1000 * limbs[2], 1000 * limbs[3]);
  EXPECT_LT(head_top, kHeadTopTolerance);
  EXPECT_LT(head, kHeadJointTolerance);
  EXPECT_LT(limbs[0], kMeshHandTolerance);
  EXPECT_LT(limbs[1], kMeshHandTolerance);
  EXPECT_LT(limbs[2], kFootTolerance);
  EXPECT_LT(limbs[3], kFootTolerance);
  EXPECT_GT(mesh.vertices(ordered.hands[0], 0), 0.0);  // left is +X
  EXPECT_LT(mesh.vertices(ordered.hands[1], 0), 0.0);
  EXPECT_GT(mesh.vertices(ordered.feet[0], 0), 0.0);
  EXPECT_LT(mesh.vertices(ordered.feet[1], 0), 0.0);
  // Geodesic relations behind the labels: the head is nearer the hands than the feet.
  EXPECT_LT(result.pairwise_geodesic(0, 2), result.pairwise_geodesic(0, 3));
}

VirtualScan posedScan(ScanMode mode) {
  const BodyParameters parameters = randomPlausibleBody(model(), 11);
  VirtualScanOptions options;
  options.mode = mode;
  options.remesh_vertices = 8000;
  options.num_points = 20000;
  options.noise_mm = 1.0;
  options.seed = 3;
  return virtualScanOfBody(model(), parameters, options);
}

TEST(Extremities, RemeshedPosedBody) {
  HUMANFIT_SKIP_WITHOUT_DEFAULT_MODEL();
  const VirtualScan scan = posedScan(ScanMode::RemeshedSurface);
  const TriangleMesh mesh = scan.mesh();
  ASSERT_GT(mesh.numFaces(), 0);
  const Points joint_positions = evaluateBody(model(), scan.parameters).posed_joints;
  expectNearJoints("remeshed posed body", mesh.vertices, findExtremities(mesh), joint_positions, scan.surface.vertices,
                   kMeshHandTolerance);
}

TEST(Extremities, PointCloudOfPosedBody) {
  HUMANFIT_SKIP_WITHOUT_DEFAULT_MODEL();
  const VirtualScan scan = posedScan(ScanMode::SurfaceSamples);
  TriangleMesh cloud;
  cloud.vertices = scan.cloud.points;
  const Points joint_positions = evaluateBody(model(), scan.parameters).posed_joints;
  expectNearJoints("point cloud of posed body", cloud.vertices, findExtremities(cloud), joint_positions,
                   scan.surface.vertices, kCloudHandTolerance);
}

TEST(Extremities, FailsCleanlyOnTooSmallShapes) {
  HUMANFIT_SKIP_WITHOUT_DEFAULT_MODEL();
  TriangleMesh tiny;
  tiny.vertices = testing::randomPoints(4, 5);
  EXPECT_EQ(testing::errorMessage([&] { findExtremities(tiny); }),
            "findExtremities: the shape has 4 vertices; at least 5 are needed for head, hands and feet");
  Extremities unknown;
  EXPECT_EQ(testing::errorMessage([&] { orderLeftRight(unknown, tiny.vertices); }),
            "orderLeftRight: the head is vertex -1, outside [0, 4)");
}

}  // namespace
}  // namespace humanfit
