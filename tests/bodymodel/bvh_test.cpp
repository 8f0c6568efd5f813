// Tests of the BVH reader, writer and forward kinematics (humanfit/bodymodel/bvh.h): a
// hand-made skeleton with hand-computed poses, round trips, the real MakeHuman and CMU
// files of the shared assets (skipped when absent), and one test per kind of malformed
// input, each checking the line and the problem its message names.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "humanfit/bodymodel/bvh.h"
#include "humanfit/core/error.h"
#include "test_support/error_message.h"
#include "test_support/file_contents.h"
#include "test_support/temporary_directory.h"

namespace humanfit {
namespace {

using testing::errorMessage;
using ::testing::HasSubstr;
using ::testing::StartsWith;

const std::string kAssets = HUMANFIT_TEST_ASSETS;
const std::string kMakeHumanPoses = kAssets + "/poses/bvh";
const std::string kCmu = kAssets + "/../mocap/cmu";

constexpr double kPi = 3.14159265358979323846;

// Line numbers of kSkeleton, for the expectations below:
//  1 HIERARCHY          12 OFFSET (head)       23 CHANNELS 0 (leg)
//  2 ROOT hips          13 CHANNELS 2          24 End Site
//  3 {                  14 End Site            25 {
//  4 OFFSET 1 2 3       15 {                   26 OFFSET 0 -4 0
//  5 CHANNELS 6         16 OFFSET 0 2 0        27 }
//  6 JOINT spine        17 }                   28 }  (leg)
//  7 {                  18 }  (head)           29 }  (hips)
//  8 OFFSET 0 10 0      19 }  (spine)          30 MOTION
//  9 CHANNELS 3 Z X Y   20 JOINT leg           31 Frames: 2
// 10 JOINT head         21 {                   32 Frame Time: 0.04
// 11 {                  22 OFFSET 2 -1 0       33, 34 the frames (11 values each)
const std::string kSkeleton =
    "HIERARCHY\n"
    "ROOT hips\n"
    "{\n"
    "\tOFFSET 1 2 3\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "\tJOINT spine\n"
    "\t{\n"
    "\t\tOFFSET 0 10 0\n"
    "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
    "\t\tJOINT head\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0 5 1\n"
    "\t\t\tCHANNELS 2 Yposition Xrotation\n"
    "\t\t\tEnd Site\n"
    "\t\t\t{\n"
    "\t\t\t\tOFFSET 0 2 0\n"
    "\t\t\t}\n"
    "\t\t}\n"
    "\t}\n"
    "\tJOINT leg\n"
    "\t{\n"
    "\t\tOFFSET 2 -1 0\n"
    "\t\tCHANNELS 0\n"
    "\t\tEnd Site\n"
    "\t\t{\n"
    "\t\t\tOFFSET 0 -4 0\n"
    "\t\t}\n"
    "\t}\n"
    "}\n";
const std::string kMotion =
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.04\n"
    "10 0 0 90 0 0 0 0 0 3 90\n"
    "0.5 -1 2 30 -20 45 10 25 -60 -1 15\n";
const std::string kText = kSkeleton + kMotion;

// `text` with its only occurrence of `from` replaced by `to` (fails the test when `from`
// does not occur exactly once, so a typo cannot make a malformed-input test vacuous).
std::string replaced(const std::string& text, const std::string& from, const std::string& to) {
  const std::size_t position = text.find(from);
  EXPECT_NE(position, std::string::npos) << "'" << from << "' is not in the text";
  EXPECT_EQ(text.find(from, position + 1), std::string::npos) << "'" << from << "' occurs more than once";
  if (position == std::string::npos) return text;
  std::string result = text;
  result.replace(position, from.size(), to);
  return result;
}

std::string parseError(const std::string& text) {
  return errorMessage([&] { parseBvh(text, "test.bvh"); });
}

// Elementary rotations written out, independent of the implementation's Eigen::AngleAxis.
Eigen::Matrix3d rotationX(double degrees) {
  const double c = std::cos(degrees * kPi / 180), s = std::sin(degrees * kPi / 180);
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, c, -s, 0, s, c;
  return r;
}
Eigen::Matrix3d rotationY(double degrees) {
  const double c = std::cos(degrees * kPi / 180), s = std::sin(degrees * kPi / 180);
  Eigen::Matrix3d r;
  r << c, 0, s, 0, 1, 0, -s, 0, c;
  return r;
}
Eigen::Matrix3d rotationZ(double degrees) {
  const double c = std::cos(degrees * kPi / 180), s = std::sin(degrees * kPi / 180);
  Eigen::Matrix3d r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

Eigen::Vector3d row(const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& matrix, int index) {
  return matrix.row(index).transpose();
}

void expectSameMotion(const BvhMotion& actual, const BvhMotion& expected) {
  ASSERT_EQ(actual.numJoints(), expected.numJoints());
  for (int j = 0; j < expected.numJoints(); ++j) {
    SCOPED_TRACE("joint " + std::to_string(j));
    EXPECT_EQ(actual.joints[j].name, expected.joints[j].name);
    EXPECT_EQ(actual.joints[j].parent, expected.joints[j].parent);
    EXPECT_EQ(actual.joints[j].offset, expected.joints[j].offset);
    EXPECT_EQ(actual.joints[j].channels, expected.joints[j].channels);
    EXPECT_EQ(actual.joints[j].first_channel, expected.joints[j].first_channel);
    EXPECT_EQ(actual.joints[j].has_end_site, expected.joints[j].has_end_site);
    EXPECT_EQ(actual.joints[j].end_site, expected.joints[j].end_site);
  }
  EXPECT_EQ(actual.frame_time, expected.frame_time);
  ASSERT_EQ(actual.frames.rows(), expected.frames.rows());
  ASSERT_EQ(actual.frames.cols(), expected.frames.cols());
  EXPECT_TRUE(actual.frames == expected.frames) << "the frames differ";
}

BvhMotion writtenAndReadBack(const BvhMotion& motion) {
  testing::TemporaryDirectory folder("humanfit_bvh_test");
  const std::string path = folder.file("motion.bvh");
  writeBvh(motion, path);
  EXPECT_EQ(folder.fileNames(), std::vector<std::string>{"motion.bvh"}) << "a temporary file was left behind";
  return readBvh(path);
}

// ---------------------------------------------------------------------------------------
// Parsing the hand-made file.

TEST(BvhParse, HandMadeSkeletonAndFrames) {
  const BvhMotion motion = parseBvh(kText, "test.bvh");
  ASSERT_EQ(motion.numJoints(), 4);
  EXPECT_EQ(motion.joints[0].name, "hips");
  EXPECT_EQ(motion.joints[1].name, "spine");
  EXPECT_EQ(motion.joints[2].name, "head");
  EXPECT_EQ(motion.joints[3].name, "leg");
  EXPECT_EQ(motion.joints[0].parent, -1);
  EXPECT_EQ(motion.joints[1].parent, 0);
  EXPECT_EQ(motion.joints[2].parent, 1);
  EXPECT_EQ(motion.joints[3].parent, 0);
  EXPECT_EQ(motion.joints[1].offset, Eigen::Vector3d(0, 10, 0));
  EXPECT_EQ(motion.joints[3].offset, Eigen::Vector3d(2, -1, 0));
  using C = BvhChannel;
  EXPECT_EQ(motion.joints[0].channels,
            (std::vector<C>{C::Xposition, C::Yposition, C::Zposition, C::Zrotation, C::Xrotation, C::Yrotation}));
  EXPECT_EQ(motion.joints[1].channels, (std::vector<C>{C::Zrotation, C::Xrotation, C::Yrotation}));
  EXPECT_EQ(motion.joints[2].channels, (std::vector<C>{C::Yposition, C::Xrotation}));
  EXPECT_TRUE(motion.joints[3].channels.empty());
  EXPECT_EQ(motion.joints[0].first_channel, 0);
  EXPECT_EQ(motion.joints[1].first_channel, 6);
  EXPECT_EQ(motion.joints[2].first_channel, 9);
  EXPECT_EQ(motion.joints[3].first_channel, 11);
  EXPECT_FALSE(motion.joints[0].has_end_site);
  EXPECT_FALSE(motion.joints[1].has_end_site);
  EXPECT_TRUE(motion.joints[2].has_end_site);
  EXPECT_EQ(motion.joints[2].end_site, Eigen::Vector3d(0, 2, 0));
  EXPECT_TRUE(motion.joints[3].has_end_site);
  EXPECT_EQ(motion.joints[3].end_site, Eigen::Vector3d(0, -4, 0));
  EXPECT_EQ(motion.numChannels(), 11);
  EXPECT_EQ(motion.numFrames(), 2);
  EXPECT_EQ(motion.frame_time, 0.04);
  EXPECT_EQ(motion.frames(0, 3), 90);
  EXPECT_EQ(motion.frames(1, 0), 0.5);
  EXPECT_EQ(motion.frames(1, 10), 15);
  EXPECT_EQ(motion.jointIndex("head"), 2);
  EXPECT_THAT(errorMessage([&] { motion.jointIndex("tail"); }),
              HasSubstr("no joint named 'tail' in the BVH motion; its 4 joints are hips, spine, head, leg"));
}

TEST(BvhParse, CrlfTabsWrappedFramesAndNamesWithSpaces) {
  std::string text = replaced(kText, "JOINT leg", "JOINT left  leg \t");
  text = replaced(text, "10 0 0 90 0 0 0 0 0 3 90\n", "10 0 0 90\n\n  0 0 0 0\t0 3\n90 ");
  std::string crlf;
  for (char character : text) crlf += character == '\n' ? std::string("\r\n") : std::string(1, character);
  const BvhMotion motion = parseBvh(crlf, "crlf.bvh");
  const BvhMotion reference = parseBvh(kText, "test.bvh");
  EXPECT_EQ(motion.joints[3].name, "left  leg");
  EXPECT_EQ(motion.jointIndex("left  leg"), 3);
  ASSERT_EQ(motion.frames.rows(), reference.frames.rows());
  ASSERT_EQ(motion.frames.cols(), reference.frames.cols());
  EXPECT_TRUE(motion.frames == reference.frames);
  EXPECT_EQ(motion.numJoints(), reference.numJoints());
}

// ---------------------------------------------------------------------------------------
// Kinematics.

TEST(BvhKinematics, HandComputedPositionsAtRightAngles) {
  // Frame 0: hips at OFFSET (1 2 3) + position channels (10 0 0), turned 90 degrees about Z
  // (x -> y, y -> -x); spine unrotated; head: OFFSET (0 5 1) + Yposition 3, Xrotation 90.
  const BvhMotion motion = parseBvh(kText, "test.bvh");
  const BvhSkeletonPose pose = bvhForwardKinematics(motion, 0);
  EXPECT_LT((row(pose.positions, 0) - Eigen::Vector3d(11, 2, 3)).norm(), 1e-12);
  EXPECT_LT((row(pose.positions, 1) - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);   // + Rz90 (0 10 0)
  EXPECT_LT((row(pose.positions, 2) - Eigen::Vector3d(-7, 2, 4)).norm(), 1e-12);  // + Rz90 (0 8 1)
  EXPECT_LT((row(pose.end_sites, 2) - Eigen::Vector3d(-7, 2, 6)).norm(), 1e-12);  // + Rz90 Rx90 (0 2 0)
  EXPECT_LT((row(pose.positions, 3) - Eigen::Vector3d(12, 4, 3)).norm(), 1e-12);  // + Rz90 (2 -1 0)
  EXPECT_LT((row(pose.end_sites, 3) - Eigen::Vector3d(16, 4, 3)).norm(), 1e-12);  // + Rz90 (0 -4 0)
  EXPECT_LT((row(pose.end_sites, 1) - row(pose.positions, 1)).norm(), 1e-15);     // no End Site
  EXPECT_LT((pose.world_rotations[2] - rotationZ(90) * rotationX(90)).norm(), 1e-12);
  EXPECT_LT((bvhLocalTranslation(motion, 0, 2) - Eigen::Vector3d(0, 8, 1)).norm(), 1e-15);
}

TEST(BvhKinematics, ChannelOrderIsTheProductInFileOrder) {
  // Frame 1: "Zrotation Xrotation Yrotation" = (30 -20 45) on the hips, (10 25 -60) on the
  // spine, so R = Rz Rx Ry; the head's Yposition -1 is added to its OFFSET's y.
  const BvhMotion motion = parseBvh(kText, "test.bvh");
  const Eigen::Matrix3d hips = rotationZ(30) * rotationX(-20) * rotationY(45);
  const Eigen::Matrix3d spine = rotationZ(10) * rotationX(25) * rotationY(-60);
  const Eigen::Matrix3d head = rotationX(15);
  EXPECT_LT((bvhLocalRotation(motion, 1, 0) - hips).norm(), 1e-12);
  EXPECT_LT((bvhLocalRotation(motion, 1, 1) - spine).norm(), 1e-12);
  EXPECT_LT((bvhLocalRotation(motion, 1, 2) - head).norm(), 1e-12);
  EXPECT_LT((bvhLocalRotation(motion, 1, 3) - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  // The reversed product is a different rotation, so the check above can tell them apart.
  EXPECT_GT((bvhLocalRotation(motion, 1, 1) - rotationY(-60) * rotationX(25) * rotationZ(10)).norm(), 0.1);

  const Eigen::Vector3d hips_position(1 + 0.5, 2 - 1, 3 + 2);
  const Eigen::Vector3d spine_position = hips_position + hips * Eigen::Vector3d(0, 10, 0);
  const Eigen::Vector3d head_position = spine_position + hips * spine * Eigen::Vector3d(0, 5 - 1, 1);
  const Eigen::Vector3d head_end = head_position + hips * spine * head * Eigen::Vector3d(0, 2, 0);
  const Eigen::Vector3d leg_position = hips_position + hips * Eigen::Vector3d(2, -1, 0);
  const BvhSkeletonPose pose = bvhForwardKinematics(motion, 1);
  EXPECT_LT((row(pose.positions, 0) - hips_position).norm(), 1e-12);
  EXPECT_LT((row(pose.positions, 1) - spine_position).norm(), 1e-12);
  EXPECT_LT((row(pose.positions, 2) - head_position).norm(), 1e-12);
  EXPECT_LT((row(pose.end_sites, 2) - head_end).norm(), 1e-12);
  EXPECT_LT((row(pose.positions, 3) - leg_position).norm(), 1e-12);
  EXPECT_LT((pose.world_rotations[2] - hips * spine * head).norm(), 1e-12);
}

TEST(BvhKinematics, PositionChannelsAddToTheOffsetAxisByAxis) {
  const BvhMotion motion = parseBvh(kText, "test.bvh");
  // All three axes: OFFSET (1 2 3) + (0.5 -1 2).
  EXPECT_EQ(bvhLocalTranslation(motion, 1, 0), Eigen::Vector3d(1.5, 1, 5));
  // Only Yposition: x and z are the OFFSET's (0 5 1), y gets -1.
  EXPECT_EQ(bvhLocalTranslation(motion, 1, 2), Eigen::Vector3d(0, 4, 1));
  // No position channels: the OFFSET.
  EXPECT_EQ(bvhLocalTranslation(motion, 1, 1), Eigen::Vector3d(0, 10, 0));
}

TEST(BvhKinematics, RestPoseAccumulatesOffsets) {
  const BvhMotion motion = parseBvh(kText, "test.bvh");
  const BvhSkeletonPose rest = bvhRestPose(motion);
  EXPECT_EQ(row(rest.positions, 0), Eigen::Vector3d(1, 2, 3));  // position channels ignored
  EXPECT_EQ(row(rest.positions, 1), Eigen::Vector3d(1, 12, 3));
  EXPECT_EQ(row(rest.positions, 2), Eigen::Vector3d(1, 17, 4));
  EXPECT_EQ(row(rest.positions, 3), Eigen::Vector3d(3, 1, 3));
  EXPECT_EQ(row(rest.end_sites, 2), Eigen::Vector3d(1, 19, 4));
  EXPECT_EQ(row(rest.end_sites, 3), Eigen::Vector3d(3, -3, 3));
  EXPECT_EQ(row(rest.end_sites, 0), Eigen::Vector3d(1, 2, 3));
  for (const Eigen::Matrix3d& rotation : rest.world_rotations) EXPECT_EQ(rotation, Eigen::Matrix3d::Identity());
  // A frame of zeros is the rest pose.
  BvhMotion still = motion;
  still.frames.setZero();
  const BvhSkeletonPose zero = bvhForwardKinematics(still, 0);
  EXPECT_LT((zero.positions - rest.positions).norm(), 1e-15);
  EXPECT_LT((zero.end_sites - rest.end_sites).norm(), 1e-15);
}

TEST(BvhKinematics, FrameAndJointOutOfRangeThrow) {
  const BvhMotion motion = parseBvh(kText, "test.bvh");
  EXPECT_THAT(errorMessage([&] { bvhForwardKinematics(motion, 2); }),
              HasSubstr("BVH frame 2 is out of range (the motion has 2 frames, counted from 0)"));
  EXPECT_THAT(errorMessage([&] { bvhForwardKinematics(motion, -1); }), HasSubstr("BVH frame -1 is out of range"));
  EXPECT_THAT(errorMessage([&] { bvhLocalRotation(motion, 0, 4); }),
              HasSubstr("BVH joint 4 is out of range (the motion has 4 joints)"));
  BvhMotion narrow = motion;
  narrow.frames.conservativeResize(2, 10);
  EXPECT_THAT(errorMessage([&] { bvhForwardKinematics(narrow, 0); }),
              HasSubstr("BVH joint 'head': its channels (from column 9) lie outside the 10 columns"));
}

// ---------------------------------------------------------------------------------------
// Writing.

TEST(BvhRoundTrip, HandMadeFileIsReadBackExactly) {
  const BvhMotion motion = parseBvh(kText, "test.bvh");
  expectSameMotion(writtenAndReadBack(motion), motion);
}

TEST(BvhRoundTrip, AwkwardNumbersAreReadBackExactly) {
  BvhMotion motion = parseBvh(kText, "test.bvh");
  std::mt19937_64 generator(7);
  std::uniform_real_distribution<double> uniform(-1000, 1000);
  for (Eigen::Index k = 0; k < motion.frames.size(); ++k) motion.frames(k) = uniform(generator) / 3;
  motion.frames(0, 0) = 1e-300;
  motion.frames(0, 1) = -0.0;
  motion.frames(0, 2) = 0.1 + 0.2;
  motion.joints[1].offset = Eigen::Vector3d(1.0 / 3, -2.0 / 7, 5e-17);
  motion.joints[2].end_site = Eigen::Vector3d(1e22, -1e-22, 123456789.123456789);
  motion.frame_time = 1.0 / 120;
  expectSameMotion(writtenAndReadBack(motion), motion);
}

TEST(BvhRoundTrip, UnwritableMotionsAreRefusedWithoutWriting) {
  testing::TemporaryDirectory folder("humanfit_bvh_test");
  const std::string path = folder.file("motion.bvh");
  const BvhMotion good = parseBvh(kText, "test.bvh");

  BvhMotion out_of_order = good;  // leg (child of hips) before head (child of spine)
  std::swap(out_of_order.joints[2], out_of_order.joints[3]);
  out_of_order.joints[2].first_channel = 9;
  out_of_order.joints[3].first_channel = 9;
  EXPECT_THAT(errorMessage([&] { writeBvh(out_of_order, path); }),
              HasSubstr("joint 3 ('head'): the joints are not in depth-first order"));
  BvhMotion bad_value = good;
  bad_value.frames(1, 4) = std::nan("");
  EXPECT_THAT(errorMessage([&] { writeBvh(bad_value, path); }),
              HasSubstr(path + ": cannot write the BVH motion: frame 1, column 4 is not a finite number"));
  BvhMotion bad_name = good;
  bad_name.joints[1].name = "spine ";
  EXPECT_THAT(errorMessage([&] { writeBvh(bad_name, path); }),
              HasSubstr("joint 1 ('spine '): a name cannot start or end with white space"));
  BvhMotion bad_columns = good;
  bad_columns.frames.conservativeResize(2, 12);
  EXPECT_THAT(errorMessage([&] { writeBvh(bad_columns, path); }),
              HasSubstr("frames has 12 columns but the joints have 11 channels"));
  EXPECT_TRUE(folder.fileNames().empty());
}

TEST(BvhRoundTrip, CmuTakeIsReadBackExactly) {
  const std::string path = kCmu + "/131_01.bvh";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no CMU take at " << path;
  const BvhMotion motion = readBvh(path);
  expectSameMotion(writtenAndReadBack(motion), motion);
}

TEST(BvhRoundTrip, MakeHumanPosesAreReadBackExactly) {
  for (const char* name : {"fight01", "fight02"}) {
    const std::string path = kMakeHumanPoses + "/" + name + ".bvh";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "no MakeHuman pose at " << path;
    SCOPED_TRACE(name);
    const BvhMotion motion = readBvh(path);
    expectSameMotion(writtenAndReadBack(motion), motion);
  }
}

// ---------------------------------------------------------------------------------------
// The real files.

TEST(BvhRealFiles, MakeHumanPosesUseTheDefaultSkeleton) {
  const std::string fight01 = kMakeHumanPoses + "/fight01.bvh";
  if (!std::filesystem::exists(fight01)) GTEST_SKIP() << "no MakeHuman poses at " << kMakeHumanPoses;
  using C = BvhChannel;
  const std::vector<C> six = {C::Xposition, C::Yposition, C::Zposition, C::Xrotation, C::Yrotation, C::Zrotation};
  const std::vector<C> three = {C::Xrotation, C::Yrotation, C::Zrotation};

  const BvhMotion first = readBvh(fight01);
  ASSERT_EQ(first.numJoints(), 163);
  EXPECT_EQ(first.numFrames(), 1);
  EXPECT_EQ(first.numChannels(), 6 * 163);
  EXPECT_EQ(first.joints[0].name, "root");
  EXPECT_EQ(first.joints[0].offset, Eigen::Vector3d(0, 0.7609, 0.5639));
  for (const BvhJoint& joint : first.joints) EXPECT_EQ(joint.channels, six) << joint.name;

  const BvhMotion second = readBvh(kMakeHumanPoses + "/fight02.bvh");
  ASSERT_EQ(second.numJoints(), 163);
  EXPECT_EQ(second.joints[0].channels, six);
  for (int j = 1; j < second.numJoints(); ++j) EXPECT_EQ(second.joints[j].channels, three) << second.joints[j].name;
  EXPECT_EQ(second.joints[0].offset, Eigen::Vector3d(0, 0.6394, 0.6314));

  // Every pose has exactly the bones of rig.default.json as joints, with the rig's parents.
  // The order is not the same in all files: fight02 lists the root's children pelvis.R
  // first, fight01 spine05, so joints are matched by name.
  std::ifstream rig_file(kAssets + "/rigs/standard/rig.default.json");
  ASSERT_TRUE(rig_file) << "rig.default.json is missing";
  const nlohmann::json rig = nlohmann::json::parse(rig_file);
  ASSERT_EQ(rig.size(), 163u);
  EXPECT_EQ(first.joints[1].name, "spine05");
  EXPECT_EQ(second.joints[1].name, "pelvis.R");
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kMakeHumanPoses)) {
    if (entry.path().extension() != ".bvh") continue;
    SCOPED_TRACE(entry.path().filename().string());
    const BvhMotion motion = readBvh(entry.path().string());
    ASSERT_EQ(motion.numJoints(), 163);
    EXPECT_EQ(motion.numFrames(), 1);
    for (const BvhJoint& joint : motion.joints) {
      ASSERT_TRUE(rig.contains(joint.name)) << joint.name;
      const std::string parent = rig[joint.name]["parent"].get<std::string>();
      EXPECT_EQ(parent, joint.parent < 0 ? std::string() : motion.joints[joint.parent].name) << joint.name;
    }
    ++files;
  }
  EXPECT_EQ(files, 15);
}

TEST(BvhRealFiles, CmuTakesHaveTheDocumentedLayout) {
  if (!std::filesystem::exists(kCmu + "/131_01.bvh")) GTEST_SKIP() << "no CMU takes at " << kCmu;
  using C = BvhChannel;
  const std::vector<std::string> names = {
      "Hips",        "LHipJoint",     "LeftHip",      "LeftKnee",   "LeftAnkle", "LeftToe",  "RHipJoint", "RightHip",
      "RightKnee",   "RightAnkle",    "RightToe",     "lowerback",  "Chest",     "Chest2",   "lowerneck", "Neck",
      "Head",        "LeftCollar",    "LeftShoulder", "LeftElbow",  "LeftWrist", "lhand",    "LFingers",  "LThumb",
      "RightCollar", "RightShoulder", "RightElbow",   "RightWrist", "rhand",     "RFingers", "RThumb"};
  const std::vector<std::pair<std::string, int>> takes = {{"131_01", 994}, {"131_02", 1247}, {"131_03", 1102}};
  for (const auto& [take, frames] : takes) {
    SCOPED_TRACE(take);
    const BvhMotion motion = readBvh(kCmu + "/" + take + ".bvh");
    ASSERT_EQ(motion.numJoints(), 31);
    EXPECT_EQ(motion.numFrames(), frames);
    EXPECT_NEAR(motion.frame_time, 1.0 / 120, 1e-6);
    EXPECT_EQ(motion.numChannels(), 6 + 3 * 30);
    for (int j = 0; j < 31; ++j) EXPECT_EQ(motion.joints[j].name, names[j]);
    EXPECT_EQ(motion.joints[0].offset, Eigen::Vector3d::Zero());
    EXPECT_EQ(motion.joints[0].channels,
              (std::vector<C>{C::Xposition, C::Yposition, C::Zposition, C::Zrotation, C::Yrotation, C::Xrotation}));
    // Not one order for all: the arms from the shoulders down (12 joints) are "Zrotation
    // Xrotation Yrotation", the other 18 "Zrotation Yrotation Xrotation".
    for (int j = 1; j < 31; ++j) {
      const bool arm = (j >= 18 && j <= 23) || j >= 25;
      EXPECT_EQ(motion.joints[j].channels, arm ? (std::vector<C>{C::Zrotation, C::Xrotation, C::Yrotation})
                                               : (std::vector<C>{C::Zrotation, C::Yrotation, C::Xrotation}))
          << motion.joints[j].name;
    }
    EXPECT_EQ(motion.joints[motion.jointIndex("LeftKnee")].parent, motion.jointIndex("LeftHip"));
  }
  const BvhMotion first = readBvh(kCmu + "/131_01.bvh");
  EXPECT_EQ(first.frames(0, 0), 5.23);
  EXPECT_EQ(first.frames(0, 1), 16.9002);
  EXPECT_EQ(first.joints[2].offset, Eigen::Vector3d(1.24777, -1.64261, 0.71711));
}

TEST(BvhRealFiles, CmuRootFollowsItsChannelsAndBonesStayRigid) {
  const std::string path = kCmu + "/131_01.bvh";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no CMU take at " << path;
  const BvhMotion motion = readBvh(path);
  const BvhSkeletonPose rest = bvhRestPose(motion);
  for (int frame = 0; frame < motion.numFrames(); frame += 97) {
    const BvhSkeletonPose pose = bvhForwardKinematics(motion, frame);
    // The root's OFFSET is 0, so it is where its position channels say.
    EXPECT_LT((row(pose.positions, 0) - motion.frames.row(frame).head<3>().transpose()).norm(), 1e-12);
    for (int j = 1; j < motion.numJoints(); ++j) {
      const int parent = motion.joints[j].parent;
      EXPECT_NEAR((row(pose.positions, j) - row(pose.positions, parent)).norm(),
                  (row(rest.positions, j) - row(rest.positions, parent)).norm(), 1e-9);
    }
  }
}

// MakeHuman's non-root position channels are displacements from the rest skeleton (about
// 1e-5), and its root's stand the figure on the rest skeleton's floor: the reasons the
// channels add to the OFFSET instead of replacing it (which would collapse fight01, whose
// 163 joints all have position channels, into a point, and sink standing02 by the root's
// OFFSET height, 0.63 units).
TEST(BvhRealFiles, MakeHumanPositionChannelsAreDisplacementsFromTheRestSkeleton) {
  const std::string fight01 = kMakeHumanPoses + "/fight01.bvh";
  if (!std::filesystem::exists(fight01)) GTEST_SKIP() << "no MakeHuman poses at " << kMakeHumanPoses;
  {
    const BvhMotion motion = readBvh(fight01);
    const BvhSkeletonPose rest = bvhRestPose(motion);
    const BvhSkeletonPose pose = bvhForwardKinematics(motion, 0);
    for (int j = 1; j < motion.numJoints(); ++j) {
      const int parent = motion.joints[j].parent;
      EXPECT_NEAR((row(pose.positions, j) - row(pose.positions, parent)).norm(),
                  (row(rest.positions, j) - row(rest.positions, parent)).norm(), 1e-3)
          << motion.joints[j].name;
    }
  }
  {
    const BvhMotion motion = readBvh(kMakeHumanPoses + "/standing02.bvh");
    const double rest_floor = bvhRestPose(motion).positions.col(2).minCoeff();  // Z is up in these files
    const double posed_floor = bvhForwardKinematics(motion, 0).positions.col(2).minCoeff();
    EXPECT_NEAR(posed_floor, rest_floor, 0.05);
    EXPECT_GT(motion.joints[0].offset.z(), 0.5);  // so replacing the OFFSET would fail the line above
  }
}

// ---------------------------------------------------------------------------------------
// Malformed input: one test per kind, each checking the line and the problem named.

TEST(BvhMalformed, MissingHierarchy) {
  EXPECT_THAT(parseError(kText.substr(kText.find('\n') + 1)),
              HasSubstr("test.bvh: line 1: expected 'HIERARCHY' as the first line of a BVH file, found 'ROOT hips'"));
  EXPECT_THAT(parseError(replaced(kText, "HIERARCHY", "hierarchy")),
              HasSubstr("test.bvh: line 1: expected 'HIERARCHY'"));
}

TEST(BvhMalformed, UnknownKeyword) {
  EXPECT_THAT(parseError(replaced(kText, "\tJOINT leg", "\tJIONT leg")),
              HasSubstr("test.bvh: line 20: unknown keyword 'JIONT' in joint 'hips' (opened on line 3) "
                        "(expected JOINT, End Site or '}')"));
  EXPECT_THAT(parseError(replaced(kText, "\t\tCHANNELS 0\n", "\t\tCHANNELS 0\n\t\tOFFSET 1 1 1\n")),
              HasSubstr("test.bvh: line 24: a second OFFSET in joint 'leg'"));
}

TEST(BvhMalformed, OffsetWithTwoNumbers) {
  EXPECT_THAT(parseError(replaced(kText, "OFFSET 0 10 0", "OFFSET 0 10")),
              HasSubstr("test.bvh: line 8: OFFSET of joint 'spine' needs exactly 3 numbers, found 2"));
  EXPECT_THAT(parseError(replaced(kText, "OFFSET 0 10 0", "OFFSET 0 ten 0")),
              HasSubstr("test.bvh: line 8: OFFSET of joint 'spine': cannot parse 'ten' as a number"));
  EXPECT_THAT(parseError(replaced(kText, "OFFSET 0 10 0", "OFFSET 0 inf 0")),
              HasSubstr("test.bvh: line 8: OFFSET of joint 'spine': 'inf' is not a finite number"));
}

TEST(BvhMalformed, BadChannelName) {
  EXPECT_THAT(parseError(replaced(kText, "CHANNELS 3 Zrotation Xrotation Yrotation",
                                  "CHANNELS 3 Zrotation Xrotation Wrotation")),
              HasSubstr("test.bvh: line 9: CHANNELS of joint 'spine': unknown channel name 'Wrotation'"));
  // Names are case-sensitive, as in the format's definition.
  EXPECT_THAT(parseError(replaced(kText, "CHANNELS 3 Zrotation Xrotation Yrotation",
                                  "CHANNELS 3 zrotation Xrotation Yrotation")),
              HasSubstr("test.bvh: line 9: CHANNELS of joint 'spine': unknown channel name 'zrotation'"));
}

TEST(BvhMalformed, RepeatedChannel) {
  EXPECT_THAT(parseError(replaced(kText, "CHANNELS 3 Zrotation Xrotation Yrotation",
                                  "CHANNELS 3 Zrotation Xrotation Zrotation")),
              HasSubstr("test.bvh: line 9: CHANNELS of joint 'spine': the channel 'Zrotation' appears twice"));
}

TEST(BvhMalformed, ChannelsCountMismatch) {
  EXPECT_THAT(
      parseError(replaced(kText, "CHANNELS 2 Yposition Xrotation", "CHANNELS 3 Yposition Xrotation")),
      HasSubstr("test.bvh: line 13: CHANNELS of joint 'head': CHANNELS 3 declares 3 channels but 2 names follow"));
  EXPECT_THAT(
      parseError(replaced(kText, "CHANNELS 2 Yposition Xrotation", "CHANNELS 1 Yposition Xrotation")),
      HasSubstr("test.bvh: line 13: CHANNELS of joint 'head': CHANNELS 1 declares 1 channels but 2 names follow"));
}

TEST(BvhMalformed, HugeChannelCount) {
  EXPECT_THAT(
      parseError(replaced(kText, "CHANNELS 0", "CHANNELS 1000000")),
      HasSubstr("test.bvh: line 23: CHANNELS of joint 'leg': '1000000' channels, but a joint has 0 to 6 channels"));
  EXPECT_THAT(
      parseError(replaced(kText, "CHANNELS 0", "CHANNELS 99999999999999999999999")),
      HasSubstr("test.bvh: line 23: CHANNELS of joint 'leg': expected 'CHANNELS <n> <names>' with n an integer"));
  EXPECT_THAT(parseError(replaced(kText, "CHANNELS 0", "CHANNELS -1")),
              HasSubstr("test.bvh: line 23: CHANNELS of joint 'leg': '-1' channels, but a joint has 0 to 6 channels"));
}

TEST(BvhMalformed, DuplicateOrEmptyJointName) {
  EXPECT_THAT(parseError(replaced(kText, "JOINT leg", "JOINT spine")),
              HasSubstr("test.bvh: line 20: the joint name 'spine' is used twice (first on line 6)"));
  EXPECT_THAT(parseError(replaced(kText, "JOINT leg", "JOINT   ")),
              HasSubstr("test.bvh: line 20: JOINT without a name"));
}

TEST(BvhMalformed, UnclosedBrace) {
  // The hips' closing brace (line 29) is missing: MOTION comes inside the hierarchy.
  EXPECT_THAT(parseError(kSkeleton.substr(0, kSkeleton.size() - 2) + kMotion),
              HasSubstr("test.bvh: line 29: MOTION before the hierarchy is closed: expected '}' in joint 'hips' "
                        "(opened on line 3)"));
  // The file ends inside the head's block.
  EXPECT_THAT(parseError(kText.substr(0, kText.find("\t\t}\n\t}\n\tJOINT leg"))),
              HasSubstr("test.bvh: line 17: the file ended inside the hierarchy: joint 'head' opened on line 11 "
                        "is not closed (3 '{' without '}')"));
  EXPECT_THAT(parseError(replaced(kText, "JOINT head\n\t\t{\n", "JOINT head\n")),
              HasSubstr("test.bvh: line 11: expected '{' after joint 'head' on line 10, found 'OFFSET 0 5 1'"));
}

TEST(BvhMalformed, ExtraClosingBrace) {
  EXPECT_THAT(parseError(kSkeleton + "}\n" + kMotion),
              HasSubstr("test.bvh: line 30: an extra '}': the ROOT's block was already closed on line 29"));
}

TEST(BvhMalformed, SecondRoot) {
  EXPECT_THAT(parseError(kSkeleton + "ROOT other\n{\n\tOFFSET 0 0 0\n\tCHANNELS 0\n}\n" + kMotion),
              HasSubstr("test.bvh: line 30: a second ROOT: a BVH file has exactly one ROOT (the first, 'hips', "
                        "ended on line 29)"));
}

TEST(BvhMalformed, EndSiteWithAJointInside) {
  EXPECT_THAT(parseError(replaced(kText, "\t\t\t\tOFFSET 0 2 0\n", "\t\t\t\tOFFSET 0 2 0\n\t\t\t\tJOINT nose\n")),
              HasSubstr("test.bvh: line 17: an End Site holds only an OFFSET: expected '}' to close the End Site of "
                        "joint 'head' (opened on line 15), found 'JOINT nose'"));
  EXPECT_THAT(parseError(replaced(kText, "\t\t\t\tOFFSET 0 2 0\n", "\t\t\t\tJOINT nose\n")),
              HasSubstr("test.bvh: line 16: an End Site holds only an OFFSET: expected 'OFFSET x y z' in the End "
                        "Site of joint 'head', found 'JOINT nose'"));
  EXPECT_THAT(parseError(replaced(kText, "\t\t\t\tOFFSET 0 2 0\n", "\t\t\t\tOFFSET 0 2 0\n\t\t\t\tCHANNELS 0\n")),
              HasSubstr("test.bvh: line 17: an End Site holds only an OFFSET"));
  EXPECT_THAT(parseError(replaced(kText, "\t\t\t}\n\t\t}\n\t}\n",
                                  "\t\t\t}\n\t\t\tEnd Site\n\t\t\t{\n\t\t\t\tOFFSET 0 1 0\n\t\t\t}\n\t\t}\n\t}\n")),
              HasSubstr("test.bvh: line 18: joint 'head' has a second End Site"));
}

TEST(BvhMalformed, MissingMotion) {
  EXPECT_THAT(parseError(replaced(kText, "MOTION\n", "")),
              HasSubstr("test.bvh: line 30: expected MOTION after the hierarchy, found 'Frames: 2'"));
  EXPECT_THAT(parseError(kSkeleton),
              HasSubstr("test.bvh: line 29: the file ended after the hierarchy (expected MOTION)"));
  EXPECT_THAT(parseError(kSkeleton + "MOTION\n"), HasSubstr("test.bvh: line 30: the file ended after MOTION"));
}

TEST(BvhMalformed, FrameCountNegativeOrNotANumber) {
  EXPECT_THAT(parseError(replaced(kText, "Frames: 2", "Frames: -2")),
              HasSubstr("test.bvh: line 31: the frame count -2 is negative"));
  EXPECT_THAT(parseError(replaced(kText, "Frames: 2", "Frames: two")),
              HasSubstr("test.bvh: line 31: expected 'Frames: <count>' with the count a non-negative integer, found "
                        "'Frames: two'"));
  EXPECT_THAT(parseError(replaced(kText, "Frames: 2", "Frames: 2.5")),
              HasSubstr("test.bvh: line 31: expected 'Frames: <count>'"));
  EXPECT_THAT(parseError(replaced(kText, "Frames: 2", "Frames 2")),
              HasSubstr("test.bvh: line 31: expected 'Frames: <count>' after MOTION, found 'Frames 2'"));
}

TEST(BvhMalformed, HugeFrameCountIsRefusedBeforeAllocating) {
  // 1e12 frames of 11 values would take 88 TB, and 61 bytes follow the Frame Time line: the
  // values are only counted (an attempt to allocate would throw std::bad_alloc, not a
  // humanfit::Error), and the message says where they end and which count is wrong.
  EXPECT_THAT(parseError(replaced(kText, "Frames: 2", "Frames: 1000000000000")),
              HasSubstr("test.bvh: line 34: the motion data ends in frame 3 of 1000000000000, after 0 of its 11 "
                        "values (is the file truncated, or 'Frames: 1000000000000' on line 31 wrong?)"));
  EXPECT_THAT(parseError(replaced(kText, "Frames: 2", "Frames: 9223372036854775807")),
              HasSubstr("test.bvh: line 34: the motion data ends in frame 3 of 9223372036854775807, after 0 of its"));
  EXPECT_THAT(parseError(replaced(kText, "Frames: 2", "Frames: 99999999999999999999")),
              HasSubstr("test.bvh: line 31: expected 'Frames: <count>' with the count a non-negative integer"));
  // Without channels nothing is allocated per frame, but the count must still fit an int.
  const std::string no_channels = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\n";
  EXPECT_THAT(parseError(no_channels + "Frames: 1000000000000\nFrame Time: 1\n"),
              HasSubstr("test.bvh: line 8: the frame count 1000000000000 is larger than humanfit supports"));
  EXPECT_EQ(parseBvh(no_channels + "Frames: 3\nFrame Time: 1\n", "test.bvh").numFrames(), 3);
}

TEST(BvhMalformed, FrameTimeZeroOrNegative) {
  EXPECT_THAT(parseError(replaced(kText, "Frame Time: 0.04", "Frame Time: 0")),
              HasSubstr("test.bvh: line 32: the frame time '0' must be a finite number of seconds greater than 0"));
  EXPECT_THAT(parseError(replaced(kText, "Frame Time: 0.04", "Frame Time: -0.04")),
              HasSubstr("test.bvh: line 32: the frame time '-0.04' must be a finite number of seconds greater than 0"));
  EXPECT_THAT(parseError(replaced(kText, "Frame Time: 0.04", "Frame Time: nan")),
              HasSubstr("test.bvh: line 32: the frame time 'nan' must be a finite number"));
  EXPECT_THAT(parseError(replaced(kText, "Frame Time: 0.04", "Frame Time:")),
              HasSubstr("test.bvh: line 32: expected 'Frame Time: <seconds>' with one number, found 'Frame Time:'"));
}

TEST(BvhMalformed, TooFewValues) {
  // The last frame lost its last three values; the message names the frame and the line.
  EXPECT_THAT(parseError(replaced(kText, " -60 -1 15\n", "\n")),
              HasSubstr("test.bvh: line 34: the motion data ends in frame 2 of 2, after 8 of its 11 values"));
  // The file was cut after the first frame (blank lines after it do not count).
  EXPECT_THAT(
      parseError(replaced(kText, "0.5 -1 2 30 -20 45 10 25 -60 -1 15\n", "\n\n")),
      HasSubstr("test.bvh: line 33: the motion data ends in frame 2 of 2, after 0 of its 11 values (is the file "
                "truncated, or 'Frames: 2' on line 31 wrong?)"));
  EXPECT_THAT(parseError(kSkeleton + "MOTION\nFrames: 0\n"),
              HasSubstr("test.bvh: line 31: the file ended after 'Frames:'"));
}

TEST(BvhMalformed, TooManyValues) {
  EXPECT_THAT(parseError(replaced(kText, "-1 15\n", "-1 15 7\n")),
              HasSubstr("test.bvh: line 34: text after the motion data: 'Frames: 2' with 11 channels makes 22 values, "
                        "then '7' follows"));
  EXPECT_THAT(parseError(kText + "\nHIERARCHY\n"), HasSubstr("test.bvh: line 36: text after the motion data"));
}

TEST(BvhMalformed, NonFiniteOrUnparsableValue) {
  EXPECT_THAT(parseError(replaced(kText, "10 0 0 90", "10 0 0 nan")),
              HasSubstr("test.bvh: line 33: frame 1 of 2, value 4 of 11 (Zrotation of joint 'hips'): 'nan' is not a "
                        "finite number"));
  EXPECT_THAT(parseError(replaced(kText, "-60 -1 15", "-60 -inf 15")),
              HasSubstr("test.bvh: line 34: frame 2 of 2, value 10 of 11 (Yposition of joint 'head'): '-inf' is not a "
                        "finite number"));
  EXPECT_THAT(parseError(replaced(kText, "-60 -1 15", "-60 -1 1e999")),
              HasSubstr("test.bvh: line 34: frame 2 of 2, value 11 of 11 (Xrotation of joint 'head'): cannot parse "
                        "'1e999' as a number"));
  EXPECT_THAT(parseError(replaced(kText, "-60 -1 15", "-60 -1 15,")), HasSubstr("cannot parse '15,' as a number"));
}

// A chain of `depth` joints (root included), each one unit above its parent.
std::string chainFile(int depth) {
  std::string text = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 0\n";
  for (int i = 1; i < depth; ++i) text += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 0\n";
  for (int i = 0; i < depth; ++i) text += "}\n";
  return text + "MOTION\nFrames: 1\nFrame Time: 1\n";
}

TEST(BvhMalformed, DeepNestingIsBounded) {
  // 100000 nested joints are refused at the 1001st '{' (joint j1000's, line 3 + 4 * 1000),
  // without recursion, so without overflowing the stack.
  EXPECT_THAT(parseError(chainFile(100000)),
              HasSubstr("test.bvh: line 4003: the hierarchy nests more than 1000 blocks deep"));
  // 1000 are read, and posed.
  const BvhMotion motion = parseBvh(chainFile(kBvhMaxNesting), "chain.bvh");
  ASSERT_EQ(motion.numJoints(), 1000);
  EXPECT_EQ(motion.joints[999].parent, 998);
  EXPECT_EQ(row(bvhForwardKinematics(motion, 0).positions, 999), Eigen::Vector3d(0, 999, 0));
  expectSameMotion(writtenAndReadBack(motion), motion);
}

TEST(BvhMalformed, EmptyFile) {
  EXPECT_THAT(parseError(""), HasSubstr("test.bvh: line 1: the file is empty (expected 'HIERARCHY')"));
  EXPECT_THAT(parseError(" \r\n\t\n\n"), HasSubstr("test.bvh: line 1: the file is empty (expected 'HIERARCHY')"));
  EXPECT_THAT(parseError("HIERARCHY\n"),
              HasSubstr("test.bvh: line 1: the file ended after HIERARCHY (expected 'ROOT <name>')"));
}

TEST(BvhMalformed, MissingFileOrFolder) {
  testing::TemporaryDirectory folder("humanfit_bvh_test");
  const std::string missing = folder.file("no such take.bvh");
  EXPECT_THAT(errorMessage([&] { readBvh(missing); }),
              StartsWith(missing + ": cannot open the BVH file (does it exist, and is it readable?)"));
  EXPECT_THAT(errorMessage([&] { readBvh(folder.path().string()); }),
              StartsWith(folder.path().string() + ": is a folder, not a BVH file"));
  // An error inside a file names the file's path.
  const std::string broken = folder.file("broken.bvh");
  testing::writeFileBytes(broken, replaced(kText, "OFFSET 0 10 0", "OFFSET 0 10"));
  EXPECT_THAT(errorMessage([&] { readBvh(broken); }), StartsWith(broken + ": line 8: OFFSET of joint 'spine'"));
}

TEST(BvhMalformed, EveryTruncationIsAnErrorOrAShorterLastValue) {
  // Cut anywhere, the file is refused with a humanfit::Error, except where the cut falls
  // inside the very last value (which then reads as a shorter number).
  const std::size_t last_value = kText.find_last_of(' ') + 1;
  for (std::size_t size = 0; size < kText.size(); ++size) {
    bool parsed = false;
    try {
      parseBvh(kText.substr(0, size), "cut.bvh");
      parsed = true;
    } catch (const Error&) {
    }
    EXPECT_EQ(parsed, size > last_value) << "cut after " << size << " bytes";
  }
}

TEST(BvhMalformed, CorruptedBytesNeverCrash) {
  // Random byte changes either leave a valid file or give a humanfit::Error (anything else,
  // another exception or a crash, fails the test).
  std::mt19937 generator(2024);
  std::uniform_int_distribution<std::size_t> position(0, kText.size() - 1);
  std::uniform_int_distribution<int> byte(0, 255);
  int refused = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text = kText;
    for (int change = 0; change < 1 + trial % 3; ++change)
      text[position(generator)] = static_cast<char>(byte(generator));
    try {
      parseBvh(text, "corrupt.bvh");
    } catch (const Error& error) {
      EXPECT_THAT(error.what(), StartsWith("corrupt.bvh: line "));
      ++refused;
    }
  }
  EXPECT_GT(refused, 2000);
}

}  // namespace
}  // namespace humanfit
