// Start hypotheses (start_hypotheses.h): the score, the canonical poses, and the ranking of
// starts on a scan far from the rest pose.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/pose_prior.h"
#include "humanfit/bodymodel/rotation.h"
#include "humanfit/core/error.h"
#include "humanfit/core/mesh_normals.h"
#include "humanfit/fitting/pose_corpus.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "humanfit/registration/start_hypotheses.h"
#include "test_support/default_model_body.h"
#include "test_support/default_model_test.h"
#include "test_support/remeshed_scan.h"

namespace humanfit {
namespace {

using ::testing::StartsWith;

const BodyModel& model() { return testing::defaultModel(); }

TriangleMesh bodyMesh(const BodyParameters& body) { return testing::defaultModelMesh(body); }

TriangleMesh scanOf(const BodyParameters& body) { return testing::remeshedScanWithNormals(body); }

using FitScoreTest = testing::DefaultModelTest;

TEST_F(FitScoreTest, LowOnTheTrueBodyHighTurnedRoundNearTwoFarAway) {
  const BodyParameters truth = BodyParameters::restPose(model());
  const ScoreSample sample(scanOf(truth));
  const double on_truth = fitScore(sample, bodyMesh(truth));
  BodyParameters turned = truth;
  turned.pose.segment<3>(0) = Eigen::Vector3d(0.0, M_PI, 0.0);
  const double turned_round = fitScore(sample, bodyMesh(turned));
  BodyParameters away = truth;
  away.translation = Eigen::Vector3d(2.0, 0.0, 0.0);
  const double far_away = fitScore(sample, bodyMesh(away));
  // 1 mm noise: rho(1 mm) = 1 / 101 per direction.
  EXPECT_LT(on_truth, 0.05);
  EXPECT_GT(turned_round, on_truth + 0.2);  // front and back swapped: normals disagree
  EXPECT_GT(far_away, 1.99);
  EXPECT_LE(far_away, 2.0);
}

TEST_F(FitScoreTest, RefusesAnEmptyScan) {
  EXPECT_THROW(ScoreSample(TriangleMesh{}), Error);
  EXPECT_THROW(ScoreSample(bodyMesh(BodyParameters::restPose(model())), 0), Error);
}

using CanonicalPosesTest = testing::DefaultModelTest;

TEST_F(CanonicalPosesTest, SixPosesInsideTheLimitsForTheDefaultRigStandingForOthers) {
  const std::vector<CanonicalPose> poses = canonicalPoses(model());
  std::vector<std::string> names;
  const JointLimits limits = defaultJointLimits(model());
  for (const CanonicalPose& pose : poses) {
    names.push_back(pose.name);
    EXPECT_TRUE(limits.contains(pose.pose, 1e-9)) << pose.name;
    EXPECT_EQ(pose.pose.size(), 3 * model().numJoints());
  }
  EXPECT_THAT(names, ::testing::ElementsAre("standing", "arms_up", "sitting", "kneeling", "squatting", "crouching"));
  EXPECT_TRUE(poses[0].pose.isZero());
  // Squatting: the thighs lifted well above horizontal (the knees higher than the hips).
  BodyParameters squat = BodyParameters::restPose(model());
  squat.pose = poses[4].pose;
  const Points joints = evaluateBody(model(), squat).posed_joints;
  EXPECT_GT(joints(model().jointIndex("calf_l"), 1), joints(model().jointIndex("thigh_l"), 1));

  BodyModel renamed = model();
  for (std::string& name : renamed.joint_names) name = "joint_" + name;
  const std::vector<CanonicalPose> other = canonicalPoses(renamed);
  ASSERT_EQ(other.size(), 1u);
  EXPECT_EQ(other[0].name, "standing");
}

using RankStartsTest = testing::DefaultModelTest;

TEST_F(RankStartsTest, ASquattingScanRanksABentLegStartFirst) {
  // A deep squat of the pose corpus, turned to a heading away from the rest pose's.
  const std::vector<CorpusPose> squats = wideRandomPoses(model(), 1, 3);
  const auto squat =
      std::find_if(squats.begin(), squats.end(), [](const CorpusPose& pose) { return pose.family == "deep_squat"; });
  ASSERT_NE(squat, squats.end());
  BodyParameters truth = BodyParameters::restPose(model());
  truth.pose = squat->pose;
  const Eigen::Matrix3d heading = Eigen::AngleAxisd(2.2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d root = heading * axisAngleToRotation(truth.pose.data());
  const Eigen::AngleAxisd turned(root);
  truth.pose.segment<3>(0) = turned.angle() * turned.axis();
  const TriangleMesh scan = scanOf(truth);

  std::vector<StartHypothesis> starts = canonicalStarts(model(), scan);
  EXPECT_EQ(starts.size(), 12u);  // six poses, each facing both ways
  const std::vector<StartHypothesis> ranked = rankStarts(model(), scan, starts, FitOptions());
  ASSERT_EQ(ranked.size(), starts.size());
  for (std::size_t h = 1; h < ranked.size(); ++h) EXPECT_LE(ranked[h - 1].score, ranked[h].score);
  // A squat is closest to the starts with the thighs raised (sitting, squatting, crouching).
  EXPECT_THAT(ranked.front().name,
              ::testing::AnyOf(StartsWith("squatting"), StartsWith("sitting"), StartsWith("crouching")));
  const auto standing =
      std::find_if(ranked.begin(), ranked.end(), [](const StartHypothesis& h) { return h.name == "standing"; });
  ASSERT_NE(standing, ranked.end());
  EXPECT_LT(ranked.front().score, standing->score - 0.3);

  // The coarse fits on a quarter of the scan's points reach the same ranking's head.
  HypothesisOptions quarter;
  quarter.coarse_scan_points = scan.numVertices() / 4;
  const std::vector<StartHypothesis> subset = rankStarts(model(), scan, starts, FitOptions(), quarter);
  EXPECT_EQ(subset.front().name.substr(0, subset.front().name.find(',')),
            ranked.front().name.substr(0, ranked.front().name.find(',')));
  EXPECT_NEAR(subset.front().score, ranked.front().score, 0.05);
}

// The starts are coarse-fitted one per thread: the ranking, scores and fits are the same
// bit for bit on any number of threads.
TEST_F(RankStartsTest, TheRankingDoesNotDependOnTheNumberOfThreads) {
  const TriangleMesh scan = scanOf(randomPlausibleBody(model(), 7));
  std::vector<StartHypothesis> starts = canonicalStarts(model(), scan);
  starts.resize(5);
  FitOptions one_thread;
  one_thread.num_threads = 1;
  const std::vector<StartHypothesis> reference = rankStarts(model(), scan, starts, one_thread);
  for (const int threads : {2, 3}) {
    FitOptions options;
    options.num_threads = threads;
    const std::vector<StartHypothesis> ranked = rankStarts(model(), scan, starts, options);
    ASSERT_EQ(ranked.size(), reference.size());
    for (std::size_t h = 0; h < ranked.size(); ++h) {
      EXPECT_EQ(ranked[h].name, reference[h].name) << threads << " threads";
      EXPECT_EQ(ranked[h].score, reference[h].score) << ranked[h].name << ", " << threads << " threads";
      EXPECT_EQ(ranked[h].coarse.pose, reference[h].coarse.pose) << ranked[h].name << ", " << threads << " threads";
      EXPECT_EQ(ranked[h].coarse.shape, reference[h].coarse.shape) << ranked[h].name << ", " << threads << " threads";
    }
  }
}

TEST_F(RankStartsTest, AScanOfTheWrongSizeIsRefused) {
  TriangleMesh tiny = scanOf(BodyParameters::restPose(model()));
  tiny.vertices *= 0.1;
  try {
    canonicalStarts(model(), tiny);
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), ::testing::HasSubstr("times as tall as the model"));
  }
}

}  // namespace
}  // namespace humanfit
