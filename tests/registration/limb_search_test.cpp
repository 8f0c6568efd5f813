// The limb search (limb_search.h): a fit with an arm in the wrong place gets a candidate
// with the arm turned towards the scan's, and the coarse fit of the best-ranked candidate
// puts the hand where the scan's is; a leg left straight in a squat gets the other leg's
// pose, mirrored.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "humanfit/bodymodel/pose_prior.h"
#include "humanfit/core/error.h"
#include "humanfit/registration/limb_search.h"
#include "humanfit/registration/start_hypotheses.h"
#include "test_support/default_model_body.h"
#include "test_support/default_model_test.h"
#include "test_support/remeshed_scan.h"
#include "test_support/error_message.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

const BodyModel& model() { return testing::defaultModel(); }

TriangleMesh scanOf(const BodyParameters& body) { return testing::remeshedScanWithNormals(body); }

Eigen::Vector3d jointOf(const BodyParameters& body, const std::string& joint) {
  return evaluateBody(model(), body).posed_joints.row(model().jointIndex(joint)).transpose();
}
Eigen::Vector3d handOf(const BodyParameters& body) { return jointOf(body, "hand_l"); }

// The rest pose with the left arm reaching forward, level with the shoulder (the scan),
// and the rest pose itself (a fit that left the arm hanging).
struct ReachingArm {
  BodyParameters truth = BodyParameters::restPose(model());
  BodyParameters hanging = BodyParameters::restPose(model());
  ReachingArm() {
    const Points joints = evaluateBody(model(), truth).rest_joints;
    const int shoulder = model().jointIndex("upperarm_l"), elbow = model().jointIndex("lowerarm_l");
    const Eigen::Vector3d bone = (joints.row(elbow) - joints.row(shoulder)).transpose();
    const Eigen::AngleAxisd forward(Eigen::Quaterniond::FromTwoVectors(bone, Eigen::Vector3d::UnitZ()));
    truth.pose.segment<3>(3 * shoulder) = forward.angle() * forward.axis();
  }
};

using LimbSearchTest = testing::DefaultModelTest;

TEST_F(LimbSearchTest, AHangingArmGetsACandidateReachingForwardAndItsFitFindsTheHand) {
  const ReachingArm arm;
  const TriangleMesh scan = scanOf(arm.truth);
  LimbSearchOptions options;
  const std::vector<LimbCandidate> candidates = limbCandidates(model(), scan.vertices, arm.hanging, options);
  ASSERT_EQ(candidates.size(), 16u);  // per limb (both arms, both legs) two turned, one bent, one mirrored
  for (std::size_t c = 1; c < candidates.size(); ++c) EXPECT_LE(candidates[c - 1].score, candidates[c].score);

  // The left arm's best candidate brings the hand within the directions' spacing (about
  // 20 degrees of a 0.55 m arm) of the scan's; the hanging hand is 0.6 m from it.
  const Eigen::Vector3d true_hand = handOf(arm.truth);
  ASSERT_GT((handOf(arm.hanging) - true_hand).norm(), 0.5);
  const auto left_arm =
      std::find_if(candidates.begin(), candidates.end(), [](const LimbCandidate& c) { return c.limb == "upperarm_l"; });
  ASSERT_NE(left_arm, candidates.end());
  EXPECT_LT((handOf(left_arm->parameters) - true_hand).norm(), 0.2);
  EXPECT_EQ(left_arm, candidates.begin());  // and it scores best of all limbs

  // Ranked as the pipeline ranks them, the best start's coarse fit holds the hand within 3 cm.
  std::vector<StartHypothesis> starts;
  for (const LimbCandidate& candidate : candidates) starts.push_back({candidate.limb, candidate.parameters, {}, 0.0});
  const std::vector<StartHypothesis> ranked = rankStarts(model(), scan, starts, FitOptions());
  EXPECT_EQ(ranked.front().name, "upperarm_l");
  EXPECT_LT((handOf(ranked.front().coarse) - true_hand).norm(), 0.03);
}

TEST_F(LimbSearchTest, AStraightElbowGetsABentCandidateThatKeepsTheUpperArm) {
  // The scan's left elbow bent 1.5 rad (the forearm forward), the fit's straight, with the
  // upper arm turned about its bone (a twist the rest bone does not have).
  const JointLimits limits = defaultJointLimits(model());
  const int shoulder = model().jointIndex("upperarm_l"), elbow = model().jointIndex("lowerarm_l");
  BodyParameters fitted = BodyParameters::restPose(model());
  const Points joints = evaluateBody(model(), fitted).rest_joints;
  const Eigen::Vector3d bone = (joints.row(elbow) - joints.row(shoulder)).transpose().normalized();
  fitted.pose.segment<3>(3 * shoulder) = 0.3 * bone;
  BodyParameters truth = fitted;
  truth.pose.segment<3>(3 * elbow) = limits.frames()[elbow].col(0) * 1.5;
  const Eigen::Vector3d true_hand = handOf(truth);
  ASSERT_GT((handOf(fitted) - true_hand).norm(), 0.2);

  const std::vector<LimbCandidate> candidates = limbCandidates(model(), scanOf(truth).vertices, fitted);
  const auto left_arm = std::find_if(candidates.begin(), candidates.end(), [](const LimbCandidate& c) {
    return c.limb == "upperarm_l" && c.change == "bent";
  });
  ASSERT_NE(left_arm, candidates.end());
  EXPECT_EQ(left_arm->parameters.pose.segment<3>(3 * shoulder), fitted.pose.segment<3>(3 * shoulder));
  // The nearest of the four flexions spread over the elbow's limits.
  EXPECT_LT((handOf(left_arm->parameters) - true_hand).norm(), 0.1);
}

// A squat with the thighs forward and spread and the knees deeply bent (the scan), and a
// fit that left the left leg straight: the left thigh's mirrored candidate takes the right
// leg's pose across the body's plane of symmetry, which puts the left ankle on the scan's.
TEST_F(LimbSearchTest, AStraightLegInASquatGetsTheOtherLegsPoseMirrored) {
  BodyParameters squat = BodyParameters::restPose(model());
  const auto set = [&](BodyParameters& body, const std::string& joint, const Eigen::Vector3d& rotation) {
    body.pose.segment<3>(3 * model().jointIndex(joint)) = rotation;
  };
  set(squat, "thigh_r", {-1.6, 0.1, -0.3});
  set(squat, "calf_r", {2.2, 0.0, 0.0});
  set(squat, "thigh_l", {-1.6, -0.1, 0.3});  // (x, -y, -z) of the right's
  set(squat, "calf_l", {2.2, 0.0, 0.0});
  BodyParameters straight = squat;
  set(straight, "thigh_l", Eigen::Vector3d::Zero());
  set(straight, "calf_l", Eigen::Vector3d::Zero());
  const Eigen::Vector3d true_ankle = jointOf(squat, "foot_l");
  ASSERT_GT((jointOf(straight, "foot_l") - true_ankle).norm(), 0.4);

  const std::vector<LimbCandidate> candidates = limbCandidates(model(), scanOf(squat).vertices, straight);
  const auto mirrored = std::find_if(candidates.begin(), candidates.end(), [](const LimbCandidate& c) {
    return c.limb == "thigh_l" && c.change == "mirrored";
  });
  ASSERT_NE(mirrored, candidates.end());
  EXPECT_LT((jointOf(mirrored->parameters, "foot_l") - true_ankle).norm(), 0.01);  // the rest skeleton's asymmetry
  EXPECT_TRUE(mirrored->parameters.pose.segment<3>(3 * model().jointIndex("thigh_r"))
                  .isApprox(squat.pose.segment<3>(3 * model().jointIndex("thigh_r"))));  // the other leg untouched
}

TEST_F(LimbSearchTest, TheCandidatesDoNotDependOnTheNumberOfThreads) {
  const ReachingArm arm;
  const Points scan = scanOf(arm.truth).vertices;
  LimbSearchOptions one_thread;
  one_thread.num_threads = 1;
  const std::vector<LimbCandidate> reference = limbCandidates(model(), scan, arm.hanging, one_thread);
  LimbSearchOptions three_threads;
  three_threads.num_threads = 3;
  const std::vector<LimbCandidate> candidates = limbCandidates(model(), scan, arm.hanging, three_threads);
  ASSERT_EQ(candidates.size(), reference.size());
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    EXPECT_EQ(candidates[c].limb + " " + candidates[c].change, reference[c].limb + " " + reference[c].change);
    EXPECT_EQ(candidates[c].score, reference[c].score) << c;
    EXPECT_EQ(candidates[c].parameters.pose, reference[c].parameters.pose) << c;
  }
}

TEST_F(LimbSearchTest, AModelWithoutTheDefaultRigsLimbsGetsNoCandidates) {
  BodyModel renamed = model();
  for (std::string& name : renamed.joint_names) name = "joint_" + name;
  const BodyParameters rest = BodyParameters::restPose(renamed);
  EXPECT_TRUE(limbCandidates(renamed, scanOf(BodyParameters::restPose(model())).vertices, rest).empty());
}

TEST_F(LimbSearchTest, BadInputIsRefusedWithTheReason) {
  const BodyParameters rest = BodyParameters::restPose(model());
  const Points scan = scanOf(rest).vertices;
  const auto message = [&](const Points& points, const BodyParameters& body, const LimbSearchOptions& options) {
    return testing::errorMessage([&] { limbCandidates(model(), points, body, options); });
  };
  EXPECT_THAT(message(Points(0, 3), rest, {}), HasSubstr("the scan has no points"));
  BodyParameters short_pose = rest;
  short_pose.pose.resize(6);
  EXPECT_THAT(message(scan, short_pose, {}), HasSubstr("the pose has 6 values"));
  LimbSearchOptions no_directions;
  no_directions.directions = 0;
  EXPECT_THAT(message(scan, rest, no_directions), HasSubstr("directions"));
  LimbSearchOptions no_bends;
  no_bends.bends = 0;
  EXPECT_THAT(message(scan, rest, no_bends), HasSubstr("bends"));
  LimbSearchOptions no_threads;
  no_threads.num_threads = 0;
  EXPECT_THAT(message(scan, rest, no_threads), HasSubstr("num_threads"));
  LimbSearchOptions bad_sigma;
  bad_sigma.sigma = 0.0;
  EXPECT_THAT(message(scan, rest, bad_sigma), HasSubstr("sigma"));
}

}  // namespace
}  // namespace humanfit
