// The registration self-check (self_check.h) on results whose rightness is known: the
// true body of a scan is ok; the same body turned round, with its arms swapped, with a
// forearm pushed into the torso or bent past its limits is flagged with the reason that
// names it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/pose_prior.h"
#include "humanfit/core/error.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "humanfit/registration/self_check.h"
#include "test_support/default_model_body.h"
#include "test_support/default_model_test.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

const BodyModel& model() { return testing::defaultModel(); }

// A body with the left arm raised sideways and the right one down.
BodyParameters leftArmRaised() {
  BodyParameters body = BodyParameters::restPose(model());
  body.pose.segment<3>(3 * model().jointIndex("upperarm_l")) = Eigen::Vector3d(0.0, 0.0, 1.2);
  return body;
}

TriangleMesh bodyMesh(const BodyParameters& body) { return testing::defaultModelMesh(body); }

// The body's scan: a remeshed surface of 8,000 vertices, 1 mm noise.
TriangleMesh scanOf(const BodyParameters& body) {
  VirtualScanOptions options;
  options.mode = ScanMode::RemeshedSurface;
  options.remesh_vertices = 8000;
  options.noise_mm = 1.0;
  return virtualScanOfBody(model(), body, options).mesh();
}

using SelfCheckTest = testing::DefaultModelTest;

TEST_F(SelfCheckTest, TheTrueBodyOfAScanIsOk) {
  const BodyParameters truth = leftArmRaised();
  const SelfCheck check = checkRegistration(model(), scanOf(truth), bodyMesh(truth), truth);
  EXPECT_EQ(check.status, RegistrationStatus::Ok) << check.oneLine();
  EXPECT_TRUE(check.reasons.empty());
  EXPECT_LT(check.measures.unexplained_scan_fraction, 0.005);
  EXPECT_LT(check.measures.unsupported_result_fraction, 0.01);
  EXPECT_LT(check.measures.scan_to_result_mean, 0.002);
  EXPECT_TRUE(check.measures.penetrations.empty());
  EXPECT_TRUE(check.measures.unsupported_parts.empty());
  EXPECT_TRUE(check.measures.joints_at_limits.empty());
  EXPECT_EQ(check.oneLine(), "ok");
}

TEST_F(SelfCheckTest, ArmsSwappedLeaveScanAndBodyUnexplained) {
  const BodyParameters truth = leftArmRaised();
  BodyParameters swapped = BodyParameters::restPose(model());
  swapped.pose.segment<3>(3 * model().jointIndex("upperarm_r")) = Eigen::Vector3d(0.0, 0.0, -1.2);
  const SelfCheck check = checkRegistration(model(), scanOf(truth), bodyMesh(swapped), swapped);
  EXPECT_NE(check.status, RegistrationStatus::Ok);
  EXPECT_GT(check.measures.unexplained_scan_fraction, 0.03);
  EXPECT_GT(check.measures.unsupported_result_fraction, 0.03);
  EXPECT_THAT(check.oneLine(), HasSubstr("of the scan is farther than 20.0 mm from the result"));
}

TEST_F(SelfCheckTest, ABodyTurnedRoundIsFlagged) {
  const BodyParameters truth = leftArmRaised();
  BodyParameters turned = truth;
  turned.pose.segment<3>(0) = Eigen::Vector3d(0.0, M_PI, 0.0);  // about +Y through the root
  const SelfCheck check = checkRegistration(model(), scanOf(truth), bodyMesh(turned), turned);
  EXPECT_NE(check.status, RegistrationStatus::Ok);
  EXPECT_GT(check.measures.unexplained_scan_fraction, 0.03);
}

TEST_F(SelfCheckTest, AHandOffTheScanIsReportedByItsPart) {
  // The scan's left elbow is bent, the result's straight: the hand (a fifth of the model's
  // vertices with its fingers, but a small part of the scan) lies off the scan.
  const JointLimits limits = defaultJointLimits(model());
  const int elbow = model().jointIndex("lowerarm_l");
  BodyParameters truth = BodyParameters::restPose(model());
  truth.pose.segment<3>(3 * elbow) = limits.frames()[elbow] * Eigen::Vector3d(1.0, 0.0, 0.0);
  BodyParameters straight = BodyParameters::restPose(model());
  straight.pose.segment<3>(3 * elbow) = limits.frames()[elbow] * Eigen::Vector3d(-0.7, 0.0, 0.0);
  const SelfCheck check = checkRegistration(model(), scanOf(truth), bodyMesh(straight), straight);
  ASSERT_FALSE(check.measures.unsupported_parts.empty()) << check.oneLine();
  EXPECT_EQ(check.measures.unsupported_parts.front().part, "hand_l");
  EXPECT_GT(check.measures.unsupported_parts.front().fraction, 0.6);
  EXPECT_NE(check.status, RegistrationStatus::Ok);
  EXPECT_THAT(check.oneLine(), HasSubstr("of hand_l is farther than 20.0 mm from the scan"));
  // The true body: no part off the scan.
  EXPECT_TRUE(checkRegistration(model(), scanOf(truth), bodyMesh(truth), truth).measures.unsupported_parts.empty());
}

TEST_F(SelfCheckTest, ForearmsLeftOutsideTheResultAreDeepUnexplainedScan) {
  // The scan's elbows are bent (forearms forward), the result's arms hang straight: the
  // forearms of the scan, a small share of it, are far from every part of the result.
  const JointLimits limits = defaultJointLimits(model());
  BodyParameters bent = BodyParameters::restPose(model());
  for (const char* name : {"lowerarm_l", "lowerarm_r"}) {
    const int elbow = model().jointIndex(name);
    bent.pose.segment<3>(3 * elbow) = limits.frames()[elbow] * Eigen::Vector3d(1.5, 0.0, 0.0);
  }
  const BodyParameters hanging = BodyParameters::restPose(model());
  const SelfCheck check = checkRegistration(model(), scanOf(bent), bodyMesh(hanging), hanging);
  EXPECT_GT(check.measures.deep_unexplained_scan_fraction, 0.005) << check.oneLine();
  EXPECT_THAT(check.oneLine(), HasSubstr("of the scan is farther than 50.0 mm from the result"));

  // A hand turned a little at the wrist leaves some scan past 2 cm but none past 5 cm.
  BodyParameters wrist_turned = BodyParameters::restPose(model());
  wrist_turned.pose.segment<3>(3 * model().jointIndex("hand_l")) = Eigen::Vector3d(0.0, 0.0, 0.35);
  const SelfCheck hand_off = checkRegistration(model(), scanOf(wrist_turned), bodyMesh(hanging), hanging);
  EXPECT_GT(hand_off.measures.unexplained_scan_fraction, 0.0) << hand_off.oneLine();
  EXPECT_LT(hand_off.measures.deep_unexplained_scan_fraction, 0.0005) << hand_off.oneLine();
  EXPECT_THAT(hand_off.oneLine(), Not(HasSubstr("50.0 mm")));
}

TEST_F(SelfCheckTest, AScanFarFromTheResultFails) {
  const BodyParameters truth = leftArmRaised();
  TriangleMesh scan = scanOf(truth);
  scan.vertices.col(0).array() += 0.5;  // the result half a metre away
  const SelfCheck check = checkRegistration(model(), scan, bodyMesh(truth), truth);
  EXPECT_EQ(check.status, RegistrationStatus::Failed);
  EXPECT_GT(check.measures.unexplained_scan_fraction, 0.9);
  EXPECT_THAT(check.oneLine(), HasSubstr("failed: "));
}

TEST_F(SelfCheckTest, AForearmInsideTheTorsoIsReported) {
  // The left upper arm forwards and the elbow folded back: the forearm and hand go into the
  // chest. The scan is of that same body, so only the interpenetration can flag it.
  BodyParameters body = BodyParameters::restPose(model());
  const JointLimits limits = defaultJointLimits(model());
  const int elbow = model().jointIndex("lowerarm_l");
  body.pose.segment<3>(3 * model().jointIndex("upperarm_l")) = Eigen::Vector3d(-1.2, 0.0, -0.6);
  body.pose.segment<3>(3 * elbow) = limits.frames()[elbow] * Eigen::Vector3d(2.2, 0.0, 0.0);
  SelfCheckOptions options;
  options.limit_tolerance = 10.0;  // this test is about the interpenetration alone
  const SelfCheck check = checkRegistration(model(), scanOf(body), bodyMesh(body), body, options);
  ASSERT_FALSE(check.measures.penetrations.empty()) << check.oneLine();
  const PenetratingParts& worst = check.measures.penetrations.front();
  EXPECT_THAT(worst.part + " " + worst.through, ::testing::ContainsRegex("(lowerarm_l|hand_l) .*spine"));
  EXPECT_GT(worst.deepest, 0.02);
  EXPECT_EQ(check.status, RegistrationStatus::Suspect);
  EXPECT_THAT(check.oneLine(), HasSubstr("passes through"));
}

TEST_F(SelfCheckTest, AJointPastItsLimitIsReported) {
  BodyParameters body = BodyParameters::restPose(model());
  const int knee = model().jointIndex("calf_l");
  const JointLimits limits = defaultJointLimits(model());
  // The knee bent forwards (hyperextended) by 0.6 rad: past the limit by about that much.
  body.pose.segment<3>(3 * knee) = limits.frames()[knee] * Eigen::Vector3d(-0.6, 0.0, 0.0);
  ASSERT_GT(limits.excess(body.pose.segment<3>(3 * knee), knee), 0.3);
  const SelfCheck check = checkRegistration(model(), scanOf(body), bodyMesh(body), body);
  EXPECT_EQ(check.status, RegistrationStatus::Suspect);
  EXPECT_THAT(check.measures.joints_at_limits, ::testing::ElementsAre("calf_l"));
  EXPECT_THAT(check.oneLine(), HasSubstr("past their limits: calf_l"));
}

// A far-fetched shape fits its own scan perfectly and is still flagged; a shape 1.5 standard
// deviations out in every coefficient (mean squared 2.25) is not.
TEST_F(SelfCheckTest, AShapeFarFromThePriorIsReported) {
  BodyParameters body = BodyParameters::restPose(model());
  ASSERT_GE(body.shape.size(), 10);
  for (Eigen::Index k = 0; k < body.shape.size(); ++k) body.shape[k] = k % 2 ? -1.5 : 1.5;
  const double typical = 2.25;
  const SelfCheck usual = checkRegistration(model(), scanOf(body), bodyMesh(body), body);
  EXPECT_NEAR(usual.measures.shape_distance, typical, 1e-12);
  EXPECT_EQ(usual.status, RegistrationStatus::Ok) << usual.oneLine();

  body.shape.setConstant(2.0);  // mean squared coefficient 4
  const SelfCheck check = checkRegistration(model(), scanOf(body), bodyMesh(body), body);
  EXPECT_NEAR(check.measures.shape_distance, 4.0, 1e-12);
  EXPECT_EQ(check.status, RegistrationStatus::Suspect);
  EXPECT_THAT(check.oneLine(), HasSubstr("the shape is far from the prior (mean squared shape coefficient 4.00)"));
}

TEST_F(SelfCheckTest, RefusesEmptyInputsAndParametersOfAnotherModel) {
  const BodyParameters truth = BodyParameters::restPose(model());
  const TriangleMesh body = bodyMesh(truth);
  EXPECT_THROW(checkRegistration(model(), TriangleMesh{}, body, truth), Error);
  EXPECT_THROW(checkRegistration(model(), body, TriangleMesh{}, truth), Error);
  BodyParameters wrong = truth;
  wrong.pose.resize(9);
  try {
    checkRegistration(model(), body, body, wrong);
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), HasSubstr("pose values"));
  }
}

TEST_F(SelfCheckTest, StatusNames) {
  EXPECT_EQ(registrationStatusName(RegistrationStatus::Ok), "ok");
  EXPECT_EQ(registrationStatusName(RegistrationStatus::Suspect), "suspect");
  EXPECT_EQ(registrationStatusName(RegistrationStatus::Failed), "failed");
}

}  // namespace
}  // namespace humanfit
