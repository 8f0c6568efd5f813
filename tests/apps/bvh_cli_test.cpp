// End-to-end tests of the motion-capture commands: `model pose --bvh`, `model retarget`
// and `simulate --bvh`, on BVH files written by the test from known bodies.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_test_fixture.h"
#include "humanfit/bodymodel/body_motion_bvh.h"
#include "humanfit/bodymodel/bvh.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/pose_io.h"
#include "humanfit/core/mesh_io.h"
#include "run_command.h"
#include "test_support/default_model_test.h"

namespace humanfit {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class BvhCliTest : public CliTestFixture {
 protected:
  static void SetUpTestSuite() {
    if (testing::haveDefaultModel()) model_ = new BodyModel(loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL));
  }
  void SetUp() override { HUMANFIT_SKIP_WITHOUT_DEFAULT_MODEL(); }
  static void TearDownTestSuite() {
    delete model_;
    model_ = nullptr;
  }
  static const BodyModel& model() { return *model_; }
  static std::string cli() { return std::string("'") + HUMANFIT_TEST_CLI + "'"; }

  // Three frames: the knee bending further and the body turning, 1 m off the origin.
  static std::vector<BodyParameters> bodies() {
    std::vector<BodyParameters> frames;
    for (int f = 0; f < 3; ++f) {
      BodyParameters body = BodyParameters::restPose(model());
      body.pose.segment<3>(3 * model().jointIndex("calf_l")) = Eigen::Vector3d(0.4 + 0.4 * f, 0, 0);
      body.pose.segment<3>(3 * model().jointIndex("upperarm_r")) = Eigen::Vector3d(0, 0, -0.5);
      body.pose.segment<3>(0) = Eigen::Vector3d(0, 0.5 * f, 0);
      body.translation = Eigen::Vector3d(1.0, 0.0, 0.2 * f);
      frames.push_back(body);
    }
    return frames;
  }

  void writeMotion(const std::string& name) const { writeBvh(bodyMotionToBvh(model(), bodies()), path(name)); }

 private:
  static BodyModel* model_;
};
BodyModel* BvhCliTest::model_ = nullptr;

TEST_F(BvhCliTest, PoseFromABvhFrameIsThatBody) {
  writeMotion("motion.bvh");
  const CommandResult result =
      run(cli() + " model pose --bvh " + path("motion.bvh") + " --frame 2 -o " + path("body.ply"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("retargeted with the same-names map"));
  const TriangleMesh written = readMesh(path("body.ply"));
  const TriangleMesh expected = posedMesh(model(), bodies()[2]);
  ASSERT_EQ(written.numVertices(), expected.numVertices());
  // The BVH's numbers read back exactly; the retargeted pose matches to well under 1 mm.
  EXPECT_LT((written.vertices - expected.vertices).rowwise().norm().maxCoeff(), 5e-4);
}

TEST_F(BvhCliTest, RetargetWritesOneBodyPerKeptFrame) {
  writeMotion("motion.bvh");
  const CommandResult result =
      run(cli() + " model retarget " + path("motion.bvh") + " --every 2 -o " + path("poses.jsonl"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("retargeted 2 of 3 frames"));
  std::ifstream lines(path("poses.jsonl"));
  std::string line;
  std::vector<int> frames;
  while (std::getline(lines, line)) {
    const nlohmann::json json = nlohmann::json::parse(line);
    const int frame = json.at("frame").get<int>();
    frames.push_back(frame);
    const BodyParameters read = bodyParametersFromJson(model(), json, "poses.jsonl");
    EXPECT_LT((read.translation - bodies()[frame].translation).norm(), 1e-4);
    EXPECT_NEAR(read.pose[3 * model().jointIndex("calf_l")], 0.4 + 0.4 * frame, 1e-3);
    EXPECT_LT(json.at("mean_joint_error_mm").get<double>(), 0.1);
    EXPECT_NEAR(json.at("time").get<double>(), frame / 30.0, 1e-9);
    EXPECT_TRUE(json.at("clamped").empty());
  }
  EXPECT_EQ(frames, (std::vector<int>{0, 2}));
}

TEST_F(BvhCliTest, SimulateFromABvhRecordsItInTheTruth) {
  writeMotion("motion.bvh");
  const CommandResult result = run(cli() + " simulate --bvh " + path("motion.bvh") +
                                   " --frame 1 --points 2000 --noise-mm 0 -o " + path("scan.ply"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  std::ifstream file(path("scan.truth.json"));
  const nlohmann::json truth = nlohmann::json::parse(file);
  EXPECT_EQ(truth.at("bvh_file").get<std::string>(), path("motion.bvh"));
  EXPECT_EQ(truth.at("bvh_frame").get<int>(), 1);
  const BodyParameters read = bodyParametersFromJson(model(), truth, "scan.truth.json");
  EXPECT_LT((read.translation - bodies()[1].translation).norm(), 1e-4);
}

TEST_F(BvhCliTest, BadFramesMapsAndFilesAreRefused) {
  writeMotion("motion.bvh");
  CommandResult result = run(cli() + " model pose --bvh " + path("motion.bvh") + " --frame 3 -o " + path("a.ply"));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("has 3 frames (0 to 2); --frame 3 is not one"));
  EXPECT_FALSE(fs::exists(path("a.ply")));

  result = run(cli() + " model pose --frame 1 -o " + path("a.ply"));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("--frame requires --bvh"));

  writeText("pose.json", "{}");
  result =
      run(cli() + " model pose --bvh " + path("motion.bvh") + " --pose " + path("pose.json") + " -o " + path("a.ply"));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("excludes"));

  writeText("map.json", R"({"joints": {"pelvis": "Hips"}})");
  result = run(cli() + " model retarget " + path("motion.bvh") + " --joint-map " + path("map.json") + " -o " +
               path("poses.jsonl"));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("the BVH has no joint 'Hips'"));
  EXPECT_FALSE(fs::exists(path("poses.jsonl")));

  writeText("broken.bvh", "HIERARCHY\nROOT pelvis\n{\n  OFFSET 0 0\n");
  result = run(cli() + " model retarget " + path("broken.bvh") + " -o " + path("poses.jsonl"));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("broken.bvh: line 4"));
}

TEST_F(BvhCliTest, PosePriorFromBvhHasTheFramesStatistics) {
  writeMotion("motion.bvh");
  const CommandResult result = run(cli() + " model pose-prior " + path("motion.bvh") + " -o " + path("prior.json"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("estimated from 3 retargeted frames of 1 file(s)"));
  std::ifstream file(path("prior.json"));
  const nlohmann::json prior = nlohmann::json::parse(file);
  // calf_l bends 0.4, 0.8, 1.2 rad about x: mean 0.8, sample standard deviation 0.4;
  // a joint that never moves gets the 0.05 rad floor.
  EXPECT_NEAR(prior["mean"]["calf_l"][0].get<double>(), 0.8, 1e-3);
  EXPECT_NEAR(prior["standard_deviation"]["calf_l"][0].get<double>(), 0.4, 1e-3);
  EXPECT_NEAR(prior["standard_deviation"]["head"][1].get<double>(), 0.05, 1e-9);
  // fit refuses a malformed prior, naming it, before it fits anything.
  ASSERT_EQ(run(cli() + " simulate --points 500 -o " + path("scan.ply")).exit_code, 0);
  writeText("bad_prior.json", R"({"mean": {}})");
  const CommandResult bad =
      run(cli() + " fit " + path("scan.ply") + " --pose-prior " + path("bad_prior.json") + " -o " + path("fit"));
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.output, HasSubstr("bad_prior.json: mean[\"spine_01\"] is missing"));
  EXPECT_FALSE(fs::exists(path("fit/params.json")));
}

}  // namespace
}  // namespace humanfit
