// Retargeting BVH motion onto the default model: an exact round trip through a BVH of the
// model's own skeleton, MakeHuman's 15 poses and CMU frames against their skeletons'
// joints, the frame conventions, and the skeleton map's errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "humanfit/bodymodel/body_motion_bvh.h"
#include "humanfit/bodymodel/bvh.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/pose_prior.h"
#include "humanfit/bodymodel/retarget.h"
#include "humanfit/core/error.h"
#include "../../bench/synthetic_model.h"
#include "test_support/default_model_test.h"
#include "test_support/error_message.h"
#include "test_support/temporary_directory.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

const std::string kAssets = HUMANFIT_TEST_ASSETS;
const std::string kMakeHumanPoses = kAssets + "/poses/bvh";
const std::string kCmu = kAssets + "/../mocap/cmu";

class RetargetTest : public testing::DefaultModelTest {
 protected:
  static void SetUpTestSuite() {
    if (testing::haveDefaultModel()) model_ = new BodyModel(loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL));
  }
  static void TearDownTestSuite() {
    delete model_;
    model_ = nullptr;
  }
  static const BodyModel& model() { return *model_; }

  // A pose within the joint limits: N(0, 0.3^2) per value, clamped; root turned about +Y.
  static BodyParameters randomBody(uint64_t seed) {
    std::mt19937_64 random(seed);
    std::normal_distribution<double> normal(0.0, 0.3);
    BodyParameters parameters = BodyParameters::restPose(model());
    for (int i = 3; i < parameters.pose.size(); ++i) parameters.pose[i] = normal(random);
    parameters.pose = defaultJointLimits(model()).clamp(parameters.pose);
    parameters.pose.segment<3>(0) = Eigen::Vector3d(0.1, 2.0, -0.2);
    parameters.translation = Eigen::Vector3d(0.3, 0.9, -1.2);
    return parameters;
  }

 private:
  static BodyModel* model_;
};
BodyModel* RetargetTest::model_ = nullptr;

double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return Eigen::AngleAxisd(axisAngleToRotation(a.data()).transpose() * axisAngleToRotation(b.data())).angle();
}

TEST_F(RetargetTest, RoundTripThroughTheModelsOwnSkeletonRecoversPoseAndJoints) {
  const std::vector<BodyParameters> truth = {randomBody(1), randomBody(2)};
  const BvhMotion motion = bodyMotionToBvh(model(), truth);
  ASSERT_EQ(motion.numJoints(), model().numJoints());
  const SkeletonMap map = builtinSkeletonMap(model(), motion, "round trip");
  EXPECT_EQ(map.name, "same-names");
  const BvhRetargeter retargeter(model(), motion, map);
  for (int f = 0; f < 2; ++f) {
    const RetargetedFrame result = retargeter.retarget(f);
    EXPECT_LT(result.maxJointError(), 1e-4) << "frame " << f;
    EXPECT_TRUE(result.clamped_joints.empty());
    // Every joint with a child recovers its rotation (leaves too: their rotation is copied).
    for (int k = 0; k < model().numJoints(); ++k) {
      EXPECT_LT(angleBetween(result.parameters.pose.segment<3>(3 * k), truth[f].pose.segment<3>(3 * k)), 1e-3)
          << model().joint_names[k] << " in frame " << f;
    }
    EXPECT_LT((result.parameters.translation - truth[f].translation).norm(), 1e-4);
  }
}

TEST_F(RetargetTest, RoundTripOfAnotherShapeReachesItsJoints) {
  BodyParameters truth = randomBody(4);
  truth.shape = Eigen::VectorXd::Zero(4);
  truth.shape << 0.8, -0.5, 0.3, 1.0;
  const BvhMotion motion = bodyMotionToBvh(model(), {truth});
  const BvhRetargeter retargeter(model(), motion, sameNamesSkeletonMap(model()));
  // Bone lengths (the shape fit's data) leave some of 20 betas free: the joints still land
  // within millimetres (measured: 4.1 mm at most).
  const RetargetedFrame result = retargeter.retarget(0);
  EXPECT_LT(result.meanJointError(), 0.003);
  EXPECT_LT(result.maxJointError(), 0.008);
}

TEST_F(RetargetTest, ABvhWrittenAndReadBackRetargetsTheSame) {
  const BvhMotion motion = bodyMotionToBvh(model(), {randomBody(3)});
  testing::TemporaryDirectory directory;
  const std::string path = (directory.path() / "body.bvh").string();
  writeBvh(motion, path);
  const BvhMotion read = readBvh(path);
  const RetargetedFrame direct = BvhRetargeter(model(), motion, sameNamesSkeletonMap(model())).retarget(0);
  const RetargetedFrame again = BvhRetargeter(model(), read, sameNamesSkeletonMap(model())).retarget(0);
  EXPECT_LT((direct.parameters.pose - again.parameters.pose).cwiseAbs().maxCoeff(), 1e-9);
}

TEST_F(RetargetTest, MakeHumanPosesReachTheirSkeletonWithinLimits) {
  if (!std::filesystem::exists(kMakeHumanPoses)) GTEST_SKIP() << "no MakeHuman poses at " << kMakeHumanPoses;
  const JointLimits limits = defaultJointLimits(model());
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(kMakeHumanPoses)) {
    if (entry.path().extension() == ".bvh") files.push_back(entry.path().string());
  }
  ASSERT_EQ(files.size(), 15u);
  double total = 0;
  for (const std::string& file : files) {
    const BvhMotion motion = readBvh(file);
    const SkeletonMap map = builtinSkeletonMap(model(), motion, file);
    ASSERT_EQ(map.name, "makehuman-default");
    const RetargetedFrame result = BvhRetargeter(model(), motion, map).retarget(0);
    // Measured 1.7 to 5.2 mm per pose (3.4 mm on average); the worst joint 11 to 35 mm
    // (the little fingers' tips).
    EXPECT_LT(result.meanJointError(), 0.008) << file;
    EXPECT_LT(result.maxJointError(), 0.040) << file;
    EXPECT_TRUE(limits.contains(result.parameters.pose)) << file;
    total += result.meanJointError();
  }
  EXPECT_LT(total / files.size(), 0.005);
}

TEST_F(RetargetTest, MakeHumanFramesTurnIntoHumanfitsAxes) {
  const std::string path = kMakeHumanPoses + "/standing02.bvh";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no MakeHuman poses at " << kMakeHumanPoses;
  const BvhMotion motion = readBvh(path);
  const BvhRetargeter retargeter(model(), motion, makeHumanDefaultSkeletonMap());
  const Points joints = retargeter.sourceJointPositions(0);
  const auto at = [&](const char* name) { return Eigen::Vector3d(joints.row(motion.jointIndex(name)).transpose()); };
  // Standing: the head about 0.65 m above the hips (+Y up), the toes in front of the
  // ankles (+Z forward), the left hip at +X.
  EXPECT_GT(at("head").y() - at("spine05").y(), 0.5);
  EXPECT_GT(at("toe3-1.L").z() - at("foot.L").z(), 0.08);
  EXPECT_GT(at("upperleg01.L").x() - at("upperleg01.R").x(), 0.15);
  // Decimetres to metres: a standing adult's ankles 0.7 to 0.9 m below the hips.
  EXPECT_GT(at("spine05").y() - at("foot.L").y(), 0.7);
  EXPECT_LT(at("spine05").y() - at("foot.L").y(), 0.9);
}

TEST_F(RetargetTest, CmuFramesReachTheirSkeletonWithinLimits) {
  if (!std::filesystem::exists(kCmu + "/131_01.bvh")) GTEST_SKIP() << "no CMU takes at " << kCmu;
  const JointLimits limits = defaultJointLimits(model());
  double total = 0;
  int count = 0;
  for (const char* take : {"131_01", "131_02", "131_03"}) {
    const std::string path = kCmu + "/" + take + ".bvh";
    const BvhMotion motion = readBvh(path);
    const SkeletonMap map = builtinSkeletonMap(model(), motion, path);
    ASSERT_EQ(map.name, "cmu");
    const BvhRetargeter retargeter(model(), motion, map);
    for (int frame = 0; frame < motion.numFrames(); frame += 200) {
      const RetargetedFrame result = retargeter.retarget(frame);
      const Points source = retargeter.sourceJointPositions(frame);
      // Upright whatever the frame: the head above the hips (+Y up), metres.
      EXPECT_GT(source(motion.jointIndex("Head"), 1) - source(motion.jointIndex("Hips"), 1), 0.3);
      // Measured 8.6 to 11.1 mm per frame, the worst joint 34 to 36 mm: CMU's hip joints
      // are 14 cm apart (the model's 21 cm), and its shoulders sit at the base of the neck,
      // which the model's trunk, held near CMU's trunk rotations, does not bend to reach.
      EXPECT_LT(result.meanJointError(), 0.013) << take << " frame " << frame;
      EXPECT_LT(result.maxJointError(), 0.045) << take << " frame " << frame;
      EXPECT_TRUE(limits.contains(result.parameters.pose)) << take << " frame " << frame;
      total += result.meanJointError();
      ++count;
    }
  }
  EXPECT_LT(total / count, 0.0105);
}

TEST_F(RetargetTest, UnknownSkeletonAsksForAMapFile) {
  BvhMotion motion = bodyMotionToBvh(model(), {BodyParameters::restPose(model())});
  motion.joints[0].name = "Root";
  EXPECT_THAT(testing::errorMessage([&] { builtinSkeletonMap(model(), motion, "odd.bvh"); }),
              HasSubstr("odd.bvh: its skeleton (root joint 'Root') has neither"));
  EXPECT_THAT(testing::errorMessage([&] { builtinSkeletonMap(model(), motion, "odd.bvh"); }), HasSubstr("--joint-map"));
}

TEST_F(RetargetTest, MapNamingMissingJointsIsRefused) {
  const BvhMotion motion = bodyMotionToBvh(model(), {BodyParameters::restPose(model())});
  SkeletonMap map = sameNamesSkeletonMap(model());
  map.joints[3].model_joint = "tail";
  EXPECT_THAT(testing::errorMessage([&] { BvhRetargeter(model(), motion, map); }),
              HasSubstr("skeleton map same-names: the model has no joint 'tail'"));
  map = sameNamesSkeletonMap(model());
  map.joints[3].bvh_joint = "Tail";
  EXPECT_THAT(testing::errorMessage([&] { BvhRetargeter(model(), motion, map); }),
              HasSubstr("the BVH has no joint 'Tail'"));
  map = sameNamesSkeletonMap(model());
  map.joints.erase(map.joints.begin());
  EXPECT_THAT(testing::errorMessage([&] { BvhRetargeter(model(), motion, map); }),
              HasSubstr("the model's root joint 'pelvis' must be mapped"));
  map = sameNamesSkeletonMap(model());
  for (SkeletonMapJoint& joint : map.joints) joint.same_place = false;
  EXPECT_THAT(testing::errorMessage([&] { BvhRetargeter(model(), motion, map); }),
              HasSubstr("no joint is at the same place"));
}

TEST(SkeletonMapFile, ReadsJointsAxesAndUnits) {
  const SkeletonMap map = parseSkeletonMap(
      R"({"joints": {"pelvis": "Hips", "calf_l": {"joint": "LeftKnee", "driver": "LeftHip", "same_place": false}},
          "up": "+Z", "forward": "-Y", "metres_per_unit": 0.01})",
      "map.json");
  ASSERT_EQ(map.joints.size(), 2u);
  const SkeletonMapJoint& calf = map.joints[0].model_joint == "calf_l" ? map.joints[0] : map.joints[1];
  const SkeletonMapJoint& pelvis = map.joints[0].model_joint == "calf_l" ? map.joints[1] : map.joints[0];
  EXPECT_EQ(calf.model_joint, "calf_l");
  EXPECT_EQ(calf.bvh_joint, "LeftKnee");
  EXPECT_EQ(calf.driver, "LeftHip");
  EXPECT_FALSE(calf.same_place);
  EXPECT_TRUE(calf.align_to_bone);
  EXPECT_EQ(pelvis.bvh_joint, "Hips");
  EXPECT_TRUE(pelvis.same_place);
  EXPECT_DOUBLE_EQ(map.metres_per_unit, 0.01);
  // Z up goes to +Y, -Y (forward) to +Z, and the left (+X) stays.
  EXPECT_TRUE((map.to_humanfit * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_TRUE((map.to_humanfit * -Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE((map.to_humanfit * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(map.to_humanfit.determinant(), 1.0, 1e-12);
}

TEST(SkeletonMapFile, RefusesMalformedMaps) {
  const auto error = [](const std::string& text) {
    return testing::errorMessage([&] { parseSkeletonMap(text, "map.json"); });
  };
  EXPECT_THAT(error("{"), HasSubstr("map.json: not valid JSON"));
  EXPECT_THAT(error(R"({"joints": {}})"), HasSubstr("\"joints\" must be a non-empty object"));
  EXPECT_THAT(error(R"({"joints": {"pelvis": "Hips"}, "units": 1})"), HasSubstr("unknown key \"units\""));
  EXPECT_THAT(error(R"({"joints": {"pelvis": 3}})"), HasSubstr("joints[\"pelvis\"] must be the name of a BVH joint"));
  EXPECT_THAT(error(R"({"joints": {"pelvis": {"joint": "Hips", "weight": 2}}})"), HasSubstr("unknown key \"weight\""));
  EXPECT_THAT(error(R"({"joints": {"pelvis": {"joint": "Hips", "same_place": 1}}})"),
              HasSubstr("must be true or false"));
  EXPECT_THAT(error(R"({"joints": {"pelvis": "Hips", "spine_01": "Hips"}})"),
              HasSubstr("\"Hips\" is mapped to more than one"));
  EXPECT_THAT(error(R"({"joints": {"pelvis": "Hips"}, "up": "Y"})"),
              HasSubstr("\"up\" must be one of +X -X +Y -Y +Z -Z"));
  EXPECT_THAT(error(R"({"joints": {"pelvis": "Hips"}, "up": "+Y", "forward": "-Y"})"), HasSubstr("different axes"));
  EXPECT_THAT(error(R"({"joints": {"pelvis": "Hips"}, "metres_per_unit": -1})"),
              HasSubstr("must be a positive number"));
  EXPECT_THAT(testing::errorMessage([] { readSkeletonMap("/nonexistent/map.json"); }),
              HasSubstr("/nonexistent/map.json: cannot open"));
}

TEST(RetargetOtherModel, AnSmplTreeModelThroughAMapFileRecoversItsPose) {
  // SMPL's kinematic tree (24 joints "joint_0".. "joint_23", random rest joints), its
  // motion written as a BVH whose joints are renamed "mocap_<k>", read back through a map
  // file that names them.
  const BodyModel model = bench::smplSizedModel(3);
  std::mt19937_64 random(5);
  std::normal_distribution<double> normal(0.0, 0.3);
  BodyParameters truth = BodyParameters::restPose(model);
  for (int i = 0; i < truth.pose.size(); ++i) truth.pose[i] = normal(random);
  truth.translation = Eigen::Vector3d(0.2, -0.1, 0.4);
  BvhMotion motion = bodyMotionToBvh(model, {truth});
  nlohmann::json joints = nlohmann::json::object();
  for (BvhJoint& joint : motion.joints) {
    const std::string renamed = "mocap_" + joint.name.substr(joint.name.find('_') + 1);
    joints[joint.name] = renamed;
    joint.name = renamed;
  }
  EXPECT_THAT(testing::errorMessage([&] { builtinSkeletonMap(model, motion, "smpl.bvh"); }), HasSubstr("--joint-map"));
  testing::TemporaryDirectory directory;
  const std::string map_path = (directory.path() / "map.json").string();
  std::ofstream(map_path)
      << nlohmann::json({{"joints", joints}, {"up", "+Y"}, {"forward", "+Z"}, {"metres_per_unit", 1.0}}).dump();
  const BvhRetargeter retargeter(model, motion, skeletonMapFor(model, motion, "smpl.bvh", map_path));
  const RetargetedFrame result = retargeter.retarget(0);
  EXPECT_LT(result.maxJointError(), 1e-4);
  for (int k = 0; k < model.numJoints(); ++k) {
    EXPECT_LT(angleBetween(result.parameters.pose.segment<3>(3 * k), truth.pose.segment<3>(3 * k)), 1e-3) << k;
  }
}

}  // namespace
}  // namespace humanfit
