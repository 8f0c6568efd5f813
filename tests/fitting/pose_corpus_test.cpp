// The pose corpus (fitting/pose_corpus.h): every family looks like what it says (geometric
// checks on the posed joints of the default model at zero shape), every pose lies inside
// the joint limits, the cases are deterministic and cycle the scan kinds, depth views see a
// lying and a crouching body, and the finger vertices are the hands' small share.
// Nothing is registered here.
#include <gtest/gtest.h>

#include <filesystem>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/pose_prior.h"
#include "humanfit/bodymodel/rotation.h"
#include "humanfit/core/error.h"
#include "humanfit/fitting/pose_corpus.h"
#include "test_support/default_model_test.h"

namespace humanfit {
namespace {

const BodyModel& defaultModel() {
  static const BodyModel model = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  return model;
}

constexpr int kPerFamily = 12;
const uint64_t kSeeds[] = {1, 2};

// The posed joints of one pose (zero shape) and the measures the family checks use.
class Posed {
 public:
  Posed(const BodyModel& model, const Eigen::VectorXd& pose) : model_(model) {
    BodyParameters parameters = BodyParameters::restPose(model);
    parameters.pose = pose;
    ForwardOptions options;
    options.compute_vertices = false;
    joints_ = evaluateBody(model, parameters, options).posed_joints;
  }
  Eigen::Vector3d at(const std::string& name) const { return joints_.row(model_.jointIndex(name)).transpose(); }
  double y(const std::string& name) const { return at(name).y(); }
  int lowest() const {
    Eigen::Index k;
    joints_.col(1).minCoeff(&k);
    return static_cast<int>(k);
  }
  double floor() const { return joints_.col(1).minCoeff(); }
  // Angle between thigh and shin, degrees (0: straight leg).
  double kneeFlexion(const std::string& s) const {
    return angle(at("calf" + s) - at("thigh" + s), at("foot" + s) - at("calf" + s));
  }
  // Elevation of the thigh (hip to knee) above horizontal, degrees (-90: hanging).
  double thighElevation(const std::string& s) const { return elevation(at("calf" + s) - at("thigh" + s)); }
  // Distance from shoulder (upperarm joint) to hand.
  double reach(const std::string& s) const { return (at("hand" + s) - at("upperarm" + s)).norm(); }
  // The body's left (shoulder to shoulder) and its facing direction left x up.
  Eigen::Vector3d left() const { return (at("upperarm_l") - at("upperarm_r")).normalized(); }
  Eigen::Vector3d front() const { return left().cross(at("neck_01") - at("pelvis")).normalized(); }

  static double angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
  }
  static double elevation(const Eigen::Vector3d& d) { return std::asin(d.y() / d.norm()) * 180.0 / M_PI; }

 private:
  const BodyModel& model_;
  Points joints_;
};

struct Reference {
  double arm_length;     // shoulder to elbow plus elbow to wrist, rest skeleton
  double pelvis_height;  // pelvis above the lowest joint, standing at rest
};

Reference reference(const BodyModel& model) {
  const Points rest = model.joint_regressor * model.template_vertices;
  auto joint = [&](const char* name) { return Eigen::Vector3d(rest.row(model.jointIndex(name)).transpose()); };
  return {(joint("lowerarm_l") - joint("upperarm_l")).norm() + (joint("hand_l") - joint("lowerarm_l")).norm(),
          joint("pelvis").y() - rest.col(1).minCoeff()};
}

// All poses of one family over the test seeds, with their index within the family.
std::vector<std::pair<int, Eigen::VectorXd>> familyPoses(const std::string& family) {
  std::vector<std::pair<int, Eigen::VectorXd>> out;
  for (uint64_t seed : kSeeds) {
    int index = 0;
    for (const CorpusPose& pose : wideRandomPoses(defaultModel(), kPerFamily, seed)) {
      if (pose.family == family) out.emplace_back(index++, pose.pose);
    }
  }
  EXPECT_EQ(out.size(), std::size(kSeeds) * kPerFamily) << family;
  return out;
}

bool startsWith(const std::string& name, const char* prefix) { return name.rfind(prefix, 0) == 0; }

using PoseCorpusTest = testing::DefaultModelTest;

TEST_F(PoseCorpusTest, ElevenFamiliesNamedAndOrdered) {
  const std::vector<std::string> expected = {"arms_overhead", "deep_squat", "sitting",        "kneeling",
                                             "crouching",     "twisting",   "one_leg_raised", "lying_down",
                                             "reaching",      "t_pose",     "jumping"};
  EXPECT_EQ(corpusPoseFamilies(), expected);
  const std::vector<CorpusPose> poses = wideRandomPoses(defaultModel(), 3, 7);
  ASSERT_EQ(poses.size(), 33u);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(poses[i].family, expected[i / 3]);
    EXPECT_EQ(poses[i].name, expected[i / 3] + "-" + std::to_string(i % 3));
    EXPECT_EQ(poses[i].pose.size(), 3 * defaultModel().numJoints());
  }
  EXPECT_TRUE(wideRandomPoses(defaultModel(), 0, 1).empty());
  EXPECT_THROW(wideRandomPoses(defaultModel(), -1, 1), Error);
}

TEST_F(PoseCorpusTest, EveryPoseInsideTheJointLimits) {
  const JointLimits limits = defaultJointLimits(defaultModel());
  for (uint64_t seed : {1, 2, 3}) {
    for (const CorpusPose& pose : wideRandomPoses(defaultModel(), 20, seed)) {
      EXPECT_TRUE(limits.contains(pose.pose)) << pose.name << " seed " << seed;
    }
  }
}

TEST_F(PoseCorpusTest, PosesDeterministicForASeed) {
  const std::vector<CorpusPose> a = wideRandomPoses(defaultModel(), 2, 11);
  const std::vector<CorpusPose> b = wideRandomPoses(defaultModel(), 2, 11);
  const std::vector<CorpusPose> c = wideRandomPoses(defaultModel(), 2, 12);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].name, b[i].name);
    EXPECT_TRUE(a[i].pose == b[i].pose) << a[i].name;
    EXPECT_FALSE(a[i].pose == c[i].pose) << a[i].name;
  }
}

TEST_F(PoseCorpusTest, ArmsOverheadHasBothWristsAboveTheHead) {
  for (const auto& [index, pose] : familyPoses("arms_overhead")) {
    const Posed body(defaultModel(), pose);
    EXPECT_GT(std::min(body.y("hand_l"), body.y("hand_r")) - body.y("head"), 0.15) << index;
  }
}

TEST_F(PoseCorpusTest, DeepSquatIsLowWithKneesBentAndHeelsDown) {
  const Reference ref = reference(defaultModel());
  for (const auto& [index, pose] : familyPoses("deep_squat")) {
    const Posed body(defaultModel(), pose);
    EXPECT_LT(body.y("pelvis") - body.floor(), 0.45 * ref.pelvis_height) << index;
    for (const std::string s : {"_l", "_r"}) {
      EXPECT_GT(body.kneeFlexion(s), 125.0) << index << s;
      EXPECT_GT(body.thighElevation(s), 0.0) << index << s;                     // knees above the hips
      EXPECT_LT(body.y("foot" + s) - body.y("ball" + s), 0.085) << index << s;  // heel down (rest 0.063)
    }
    EXPECT_TRUE(startsWith(defaultModel().joint_names[body.lowest()], "ball_")) << index;
  }
}

TEST_F(PoseCorpusTest, SittingHasThighsHorizontalAndShinsUpright) {
  for (const auto& [index, pose] : familyPoses("sitting")) {
    const Posed body(defaultModel(), pose);
    for (const std::string s : {"_l", "_r"}) {
      EXPECT_LT(std::abs(body.thighElevation(s)), 20.0) << index << s;
      EXPECT_LT(Posed::angle(body.at("calf" + s) - body.at("foot" + s), Eigen::Vector3d::UnitY()), 30.0) << index << s;
      EXPECT_GT(body.kneeFlexion(s), 65.0) << index << s;
      EXPECT_LT(body.kneeFlexion(s), 135.0) << index << s;
    }
  }
}

TEST_F(PoseCorpusTest, KneelingHasTheKneesOnTheFloor) {
  for (const auto& [index, pose] : familyPoses("kneeling")) {
    const Posed body(defaultModel(), pose);
    const std::string lowest = defaultModel().joint_names[body.lowest()];
    EXPECT_TRUE(startsWith(lowest, "calf_") || startsWith(lowest, "foot_") || startsWith(lowest, "ball_"))
        << index << ": lowest joint " << lowest;
    const double knees = std::max(body.y("calf_l"), body.y("calf_r"));
    EXPECT_LT(knees - body.floor(), 0.16) << index;
    EXPECT_GT(body.y("pelvis") - knees, 0.25) << index;  // upright on the knees, not squatting
  }
}

TEST_F(PoseCorpusTest, CrouchingIsLowOnTheBallsOfTheFeetLeaningForwards) {
  const Reference ref = reference(defaultModel());
  for (const auto& [index, pose] : familyPoses("crouching")) {
    const Posed body(defaultModel(), pose);
    EXPECT_LT(body.y("pelvis") - body.floor(), 0.5 * ref.pelvis_height) << index;
    EXPECT_GT(Posed::angle(body.at("neck_01") - body.at("pelvis"), Eigen::Vector3d::UnitY()), 20.0) << index;
    for (const std::string s : {"_l", "_r"}) {
      EXPECT_GT(body.kneeFlexion(s), 130.0) << index << s;
      EXPECT_GT(body.y("foot" + s) - body.y("ball" + s), 0.095) << index << s;  // heel raised (rest 0.063)
    }
  }
}

TEST_F(PoseCorpusTest, TwistingTurnsTheShouldersAgainstTheHips) {
  for (const auto& [index, pose] : familyPoses("twisting")) {
    const Posed body(defaultModel(), pose);
    Eigen::Vector3d shoulders = body.at("upperarm_l") - body.at("upperarm_r");
    Eigen::Vector3d hips = body.at("thigh_l") - body.at("thigh_r");
    shoulders.y() = hips.y() = 0.0;
    EXPECT_GT(Posed::angle(shoulders, hips), 25.0) << index;
  }
}

TEST_F(PoseCorpusTest, OneLegRaisedStandsOnAStraightLeg) {
  for (const auto& [index, pose] : familyPoses("one_leg_raised")) {
    const Posed body(defaultModel(), pose);
    const double difference = body.y("foot_l") - body.y("foot_r");
    EXPECT_GT(std::abs(difference), 0.2) << index;
    EXPECT_LT(body.kneeFlexion(difference < 0 ? "_l" : "_r"), 20.0) << index;
  }
}

TEST_F(PoseCorpusTest, LyingDownIsHorizontalOnTheBackFrontAndSides) {
  for (const auto& [index, pose] : familyPoses("lying_down")) {
    const Posed body(defaultModel(), pose);
    EXPECT_LT(std::abs(Posed::elevation(body.at("head") - body.at("pelvis"))), 30.0) << index;
    const Eigen::Vector3d front = body.front(), left = body.left();
    switch (index % 4) {
      case 0:
        EXPECT_GT(front.y(), 0.8) << index;
        break;  // on the back: facing up
      case 1:
        EXPECT_LT(front.y(), -0.8) << index;
        break;  // on the front
      case 2:
        EXPECT_LT(left.y(), -0.7) << index;
        break;  // on the left side
      default:
        EXPECT_GT(left.y(), 0.7) << index;
        break;  // on the right side
    }
  }
}

TEST_F(PoseCorpusTest, ReachingStretchesOneArmUp) {
  const Reference ref = reference(defaultModel());
  for (const auto& [index, pose] : familyPoses("reaching")) {
    const Posed body(defaultModel(), pose);
    const std::string s = body.y("hand_l") > body.y("hand_r") ? "_l" : "_r";
    EXPECT_GT(body.y("hand" + s) - body.y("upperarm" + s), 0.05) << index;
    EXPECT_GT(body.reach(s), 0.97 * ref.arm_length) << index;  // elbow straight
  }
}

TEST_F(PoseCorpusTest, TPoseHasStraightArmsOutAtShoulderHeight) {
  const Reference ref = reference(defaultModel());
  for (const auto& [index, pose] : familyPoses("t_pose")) {
    const Posed body(defaultModel(), pose);
    for (const std::string s : {"_l", "_r"}) {
      const double outwards = (s == "_l" ? 1.0 : -1.0) * (body.at("hand" + s).x() - body.at("upperarm" + s).x());
      EXPECT_LT(std::abs(body.y("hand" + s) - body.y("upperarm" + s)), 0.13) << index << s;
      EXPECT_GT(outwards, 0.9 * ref.arm_length) << index << s;
    }
  }
}

TEST_F(PoseCorpusTest, JumpingTucksTheLegsAndRaisesTheArms) {
  for (const auto& [index, pose] : familyPoses("jumping")) {
    const Posed body(defaultModel(), pose);
    for (const std::string s : {"_l", "_r"}) {
      EXPECT_GT(body.kneeFlexion(s), 70.0) << index << s;
      EXPECT_GT(body.thighElevation(s), -40.0) << index << s;  // at least 50 degrees from hanging
      EXPECT_GT(body.y("hand" + s) - body.y("upperarm" + s), 0.2) << index << s;
    }
  }
}

TEST_F(PoseCorpusTest, CasesDeterministicWithKindsCycled) {
  const BodyModel& model = defaultModel();
  const std::vector<CorpusPose> poses = wideRandomPoses(model, 2, 3);
  CorpusOptions options;
  options.seed = 5;
  const std::vector<CorpusCase> a = corpusCases(model, poses, options);
  const std::vector<CorpusCase> b = corpusCases(model, poses, options);
  options.seed = 6;
  const std::vector<CorpusCase> c = corpusCases(model, poses, options);
  ASSERT_EQ(a.size(), poses.size());
  ASSERT_EQ(b.size(), poses.size());
  const CorpusScanKind cycle[] = {CorpusScanKind::Remesh, CorpusScanKind::Cloud, CorpusScanKind::Depth};
  int differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].name, poses[i].name);
    EXPECT_EQ(a[i].family, poses[i].family);
    EXPECT_EQ(a[i].kind, cycle[i % 3]) << i;
    EXPECT_TRUE(a[i].truth.shape == b[i].truth.shape && a[i].truth.pose == b[i].truth.pose &&
                a[i].truth.translation == b[i].truth.translation && a[i].truth.scale == b[i].truth.scale)
        << i;
    EXPECT_EQ(a[i].scan_seed, b[i].scan_seed);
    EXPECT_EQ(a[i].kind, b[i].kind);
    differing += !(a[i].truth.shape == c[i].truth.shape) && !(a[i].truth.pose == c[i].truth.pose) &&
                 a[i].scan_seed != c[i].scan_seed;
    // Shape: 10 betas within +-2.5, the rest zero; the case's root is the pose's root with a
    // heading about +Y on the left; the other joints as posed.
    ASSERT_EQ(a[i].truth.shape.size(), model.numShapeComponents());
    EXPECT_LE(a[i].truth.shape.head(10).cwiseAbs().maxCoeff(), 2.5);
    EXPECT_GT(a[i].truth.shape.head(10).cwiseAbs().minCoeff(), 0.0);
    EXPECT_TRUE(a[i].truth.shape.tail(model.numShapeComponents() - 10).isZero());
    EXPECT_TRUE(a[i].truth.pose.tail(a[i].truth.pose.size() - 3) == poses[i].pose.tail(poses[i].pose.size() - 3));
    const Eigen::Matrix3d heading =
        axisAngleToRotation(a[i].truth.pose.data()) * axisAngleToRotation(poses[i].pose.data()).transpose();
    EXPECT_NEAR((heading * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-9) << i;
    EXPECT_TRUE(a[i].truth.translation.isZero());
    EXPECT_EQ(a[i].truth.scale, 1.0);
  }
  EXPECT_EQ(differing, static_cast<int>(a.size()));

  options.kinds = {CorpusScanKind::Depth, CorpusScanKind::Cloud};
  const std::vector<CorpusCase> two = corpusCases(model, poses, options);
  for (std::size_t i = 0; i < two.size(); ++i) EXPECT_EQ(two[i].kind, options.kinds[i % 2]) << i;

  EXPECT_EQ(corpusScanKindName(CorpusScanKind::Remesh), "remesh");
  EXPECT_EQ(corpusScanKindName(CorpusScanKind::Cloud), "cloud");
  EXPECT_EQ(corpusScanKindName(CorpusScanKind::Depth), "depth");

  options.kinds.clear();
  EXPECT_THROW(corpusCases(model, poses, options), Error);
  options.kinds = {CorpusScanKind::Cloud};
  std::vector<CorpusPose> wrong = {{"short", "mocap", Eigen::VectorXd::Zero(6)}};
  EXPECT_THROW(corpusCases(model, wrong, options), Error);
}

// Depth views of a lying body (the rig looks down on it) and a crouching one: every view
// keeps the whole body in its image, and together they see most of the surface.
TEST_F(PoseCorpusTest, DepthViewsSeeLyingAndCrouchingBodies) {
  const BodyModel& model = defaultModel();
  std::vector<CorpusPose> poses;
  for (const CorpusPose& pose : wideRandomPoses(model, 2, 1)) {
    if (pose.family == "lying_down" || pose.family == "crouching" || pose.family == "t_pose") poses.push_back(pose);
  }
  CorpusOptions options;
  options.kinds = {CorpusScanKind::Depth};
  options.scan_points = 4000;
  for (const CorpusCase& c : corpusCases(model, poses, options)) {
    const VirtualScanOptions scan_options = corpusScanOptions(model, c, options);
    EXPECT_EQ(scan_options.mode, ScanMode::DepthViews);
    EXPECT_EQ(scan_options.num_views, 4);
    EXPECT_EQ(scan_options.num_holes, 4);
    const VirtualScan scan = scanCorpusCase(model, c, options);
    EXPECT_GT(scan.numPoints(), 0.85 * options.scan_points) << c.name;
    EXPECT_LT(scan.numPoints(), 1.15 * options.scan_points) << c.name;
    if (c.family == "lying_down") {
      EXPECT_GT(scan_options.camera_height_fraction, 1.5) << c.name;  // cameras above the body
    } else if (c.family == "t_pose") {
      EXPECT_NEAR(scan_options.camera_height_fraction, 0.72, 0.02) << c.name;  // as for a standing body
    }
    // The whole body fits into every image: its projection onto each camera's image plane
    // stays inside the field of view.
    const Points& vertices = scan.surface.vertices;
    const Eigen::Vector3d centre = 0.5 * (vertices.colwise().minCoeff() + vertices.colwise().maxCoeff()).transpose();
    const double half_height = std::tan(0.5 * scan_options.vertical_field_of_view_degrees * M_PI / 180.0);
    const double half_width = half_height * scan_options.image_width / scan_options.image_height;
    for (int v = 0; v < scan.view_positions.rows(); ++v) {
      const Eigen::Vector3d position = scan.view_positions.row(v).transpose();
      const Eigen::Vector3d forward = (centre - position).normalized();
      const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitY()).normalized();
      const Eigen::Vector3d up = right.cross(forward);
      double worst = 0.0;
      for (Eigen::Index i = 0; i < vertices.rows(); ++i) {
        const Eigen::Vector3d offset = vertices.row(i).transpose() - position;
        const double depth = offset.dot(forward);
        ASSERT_GT(depth, 0.0);
        worst = std::max({worst, std::abs(offset.dot(right)) / (half_width * depth),
                          std::abs(offset.dot(up)) / (half_height * depth)});
      }
      EXPECT_LT(worst, 1.0) << c.name << " view " << v;
    }
    // 4000 points are about 3 cm apart: "seen" within 3 cm.
    const double seen = static_cast<double>(scan.seenSurfaceVertices(0.03).size()) / model.numVertices();
    EXPECT_GT(seen, 0.6) << c.name;
  }
}

TEST_F(PoseCorpusTest, FingerVerticesAreTheHandsSmallShare) {
  const BodyModel& model = defaultModel();
  const std::vector<bool> fingers = fingerVertices(model);
  ASSERT_EQ(static_cast<int>(fingers.size()), model.numVertices());
  const Points rest = model.joint_regressor * model.template_vertices;
  const Eigen::Vector3d hand_l = rest.row(model.jointIndex("hand_l")).transpose();
  const Eigen::Vector3d hand_r = rest.row(model.jointIndex("hand_r")).transpose();
  int left = 0, right = 0;
  for (int i = 0; i < model.numVertices(); ++i) {
    if (!fingers[i]) continue;
    const Eigen::Vector3d p = model.template_vertices.row(i).transpose();
    const double to_left = (p - hand_l).norm(), to_right = (p - hand_r).norm();
    EXPECT_LT(std::min(to_left, to_right), 0.22) << "finger vertex " << i << " far from both hands";
    (to_left < to_right ? left : right) += 1;
  }
  // The MakeHuman hands are finely meshed: 2722 of the 13380 vertices (20%) are fingers.
  const int count = left + right;
  EXPECT_GT(count, 0.15 * model.numVertices());
  EXPECT_LT(count, 0.25 * model.numVertices());
  EXPECT_EQ(left, right);
}

TEST_F(PoseCorpusTest, HandVerticesAreTheFingersAndThePalms) {
  const BodyModel& model = defaultModel();
  const std::vector<bool> fingers = fingerVertices(model);
  const std::vector<bool> hands = handVertices(model);
  const std::vector<int> joints = dominantJoints(model);
  int count = 0;
  for (int i = 0; i < model.numVertices(); ++i) {
    const std::string& joint = model.joint_names[joints[i]];
    EXPECT_EQ(hands[i], fingers[i] || joint == "hand_l" || joint == "hand_r") << "vertex " << i << " of " << joint;
    count += hands[i] ? 1 : 0;
  }
  // The default model: 3192 of the 13380 vertices (24%), the palms adding 470 to the fingers' 2722.
  EXPECT_GT(count, 0.22 * model.numVertices());
  EXPECT_LT(count, 0.28 * model.numVertices());
}

TEST_F(PoseCorpusTest, CapturedPosesAreMakeHumansAndCmuFramesWithoutHeading) {
  const std::string assets = HUMANFIT_TEST_ASSETS;
  if (!std::filesystem::exists(assets + "/poses/bvh") || !std::filesystem::exists(assets + "/../mocap/cmu")) {
    GTEST_SKIP() << "no motion capture beside " << assets;
  }
  const BodyModel& model = defaultModel();
  const std::vector<CorpusPose> poses = capturedPoses(model, assets + "/poses/bvh", assets + "/../mocap/cmu", 2, 7);
  ASSERT_EQ(poses.size(), 15u + 3u * 2u);
  EXPECT_EQ(poses.front().name, "bvh/fight01");
  EXPECT_EQ(poses.front().family, "makehuman");
  EXPECT_EQ(poses[15].family, "cmu");
  EXPECT_EQ(poses[15].name.rfind("cmu/131_01@f", 0), 0u) << poses[15].name;
  // The second frame of a take comes from its second half (994 frames in 131_01).
  EXPECT_GE(std::stoi(poses[16].name.substr(poses[16].name.find("@f") + 2)), 497);
  const JointLimits limits = defaultJointLimits(model);
  for (const CorpusPose& pose : poses) {
    EXPECT_TRUE(limits.contains(pose.pose)) << pose.name;
    // No heading: the body's forward axis, on the floor, points along +Z.
    const Eigen::Vector3d forward = axisAngleToRotation(pose.pose.data()) * Eigen::Vector3d::UnitZ();
    EXPECT_NEAR(std::atan2(forward.x(), forward.z()), 0.0, 1e-9) << pose.name;
  }
  // Deterministic for a seed; another seed draws other CMU frames, the same MakeHuman poses.
  const std::vector<CorpusPose> again = capturedPoses(model, assets + "/poses/bvh", assets + "/../mocap/cmu", 2, 7);
  const std::vector<CorpusPose> other = capturedPoses(model, assets + "/poses/bvh", assets + "/../mocap/cmu", 2, 8);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(poses[i].name, again[i].name);
    EXPECT_TRUE(poses[i].pose == again[i].pose);
  }
  EXPECT_EQ(poses[3].name, other[3].name);
  EXPECT_NE(poses[15].name, other[15].name);
  EXPECT_TRUE(capturedPoses(model, assets + "/nowhere", "", 2, 7).empty());
}

}  // namespace
}  // namespace humanfit
