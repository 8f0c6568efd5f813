// End-to-end tests of the humanfit program and the pose_body example: exit codes,
// messages, and the meshes they write checked against the library.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/pose_io.h"
#include "humanfit/core/mesh_io.h"
#include "humanfit/version.h"
#include "cli_test_fixture.h"
#include "run_command.h"
#include "test_support/default_model_test.h"
#include "test_support/random_body_model.h"

namespace humanfit {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class CliTest : public CliTestFixture {
 protected:
  void SetUp() override { HUMANFIT_SKIP_WITHOUT_DEFAULT_MODEL(); }
  static std::string cli() { return std::string("'") + HUMANFIT_TEST_CLI + "'"; }
};

// The names listed under "Subcommands:" in a help text (the first word of each line there).
std::vector<std::string> subcommandsInHelp(const std::string& help) {
  std::vector<std::string> names;
  std::istringstream lines(help);
  std::string line;
  bool listing = false;
  while (std::getline(lines, line)) {
    if (line == "Subcommands:") {
      listing = true;
    } else if (listing && !line.empty()) {
      std::istringstream words(line);
      std::string name;
      words >> name;
      names.push_back(name);
    }
  }
  return names;
}

// --version is project()'s version (the top CMakeLists.txt), as humanfit/version.h has it.
TEST(CliVersionTest, IsTheProjectVersion) {
  const CommandResult result = run(std::string("'") + HUMANFIT_TEST_CLI + "' --version");
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_EQ(result.output, std::string("humanfit ") + HUMANFIT_VERSION + "\n");
  EXPECT_THAT(HUMANFIT_VERSION, ::testing::MatchesRegex("[0-9]+\\.[0-9]+\\.[0-9]+"));
}

TEST_F(CliTest, HelpListsSubcommands) {
  const CommandResult result = run(cli() + " model --help");
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_THAT(subcommandsInHelp(result.output),
              ::testing::ElementsAre("info", "pose", "retarget", "pose-prior", "build-makehuman"))
      << result.output;
}

TEST_F(CliTest, InfoOnTheDefaultModelNamesItsPathAndJoints) {
  const CommandResult result = run(cli() + " model info");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr(HUMANFIT_TEST_DEFAULT_MODEL));
  EXPECT_THAT(result.output, HasSubstr("vertices: 13380"));
  EXPECT_THAT(result.output, HasSubstr("joints: 52"));
  EXPECT_THAT(result.output, HasSubstr("pose blend shapes: no"));
  EXPECT_THAT(result.output, HasSubstr("calf_l  thigh_l"));
}

TEST_F(CliTest, InfoOnAMissingOrCorruptFileFails) {
  CommandResult result = run(cli() + " model info " + path("missing.npz"));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("missing.npz"));
  writeText("corrupt.npz", "this is not a zip archive");
  result = run(cli() + " model info " + path("corrupt.npz"));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("corrupt.npz"));
}

TEST_F(CliTest, PoseWritesTheSameBodyAsTheLibrary) {
  writeText("pose.json", R"({"calf_l": [1.0, 0.0, 0.0], "upperarm_r": [0.0, 0.0, -0.7]})");
  const CommandResult result =
      run(cli() + " model pose --shape 1.5,-0.5 --pose " + path("pose.json") + " -o " + path("body.ply"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const TriangleMesh written = readMesh(path("body.ply"));

  const BodyModel model = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  BodyParameters parameters = BodyParameters::restPose(model);
  parameters.shape = parseShapeList(model, "1.5,-0.5");
  parameters.pose = readPoseJson(model, path("pose.json"));
  const TriangleMesh expected = posedMesh(model, parameters);
  ASSERT_EQ(written.numVertices(), expected.numVertices());
  EXPECT_TRUE((written.faces.array() == expected.faces.array()).all());
  // The PLY stores float coordinates: agreement to float precision (a few micrometres).
  EXPECT_LT((written.vertices - expected.vertices).cwiseAbs().maxCoeff(), 5e-6);
}

TEST_F(CliTest, PoseTranslationScaleAndPoseBlendShapesMatchTheLibrary) {
  // The default model has no pose blend shapes: a small random model that has them.
  const BodyModel model = testing::randomModel({-1, 0, 1, 1}, 40, 2, /*pose_blend_shapes=*/true);
  saveBodyModel(model, path("small.npz"));
  writeText("pose.json", R"({"joint_2": [0.4, 0.0, 0.3], "joint_3": [0.0, -0.6, 0.0]})");
  BodyParameters parameters = BodyParameters::restPose(model);
  parameters.pose = readPoseJson(model, path("pose.json"));
  parameters.translation = Eigen::Vector3d(0.5, -1.25, 2.0);
  parameters.scale = 1.7;
  const std::string command = cli() + " model pose " + path("small.npz") + " --pose " + path("pose.json") +
                              " --translation 0.5 -1.25 2 --scale 1.7 -o ";
  for (bool blend : {true, false}) {
    SCOPED_TRACE(blend ? "with pose blend shapes" : "--no-pose-blend-shapes");
    const std::string output = path(blend ? "blend.ply" : "plain.ply");
    const CommandResult result = run(command + output + (blend ? "" : " --no-pose-blend-shapes"));
    ASSERT_EQ(result.exit_code, 0) << result.output;
    ForwardOptions options;
    options.use_pose_blend_shapes = blend;
    const Points expected = evaluateBody(model, parameters, options).vertices;
    EXPECT_LT((readMesh(output).vertices - expected).cwiseAbs().maxCoeff(), 1e-5);  // float PLY
  }
  // The blend shapes move the vertices by millimetres here: the flag is not a no-op.
  EXPECT_GT((readMesh(path("blend.ply")).vertices - readMesh(path("plain.ply")).vertices).cwiseAbs().maxCoeff(), 1e-3);
}

TEST_F(CliTest, PoseWithAnUnknownJointFailsAndWritesNothing) {
  writeText("pose.json", R"({"knee_left": [1.0, 0.0, 0.0]})");
  const CommandResult result = run(cli() + " model pose --pose " + path("pose.json") + " -o " + path("body.ply"));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("knee_left"));
  EXPECT_FALSE(fs::exists(path("body.ply")));
}

TEST_F(CliTest, PoseWithBadShapeValuesFails) {
  CommandResult result = run(cli() + " model pose --shape 1,abc -o " + path("body.ply"));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("abc"));
  // 200 comma-separated values, more than the model's shape components.
  std::string values = "1";
  for (int i = 1; i < 200; ++i) values += ",1";
  result = run(cli() + " model pose --shape " + values + " -o " + path("body.ply"));
  EXPECT_NE(result.exit_code, 0);
  const int components = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL).numShapeComponents();
  EXPECT_THAT(result.output, HasSubstr("200 shape values given but the model has " + std::to_string(components) +
                                       " shape components"));
  EXPECT_FALSE(fs::exists(path("body.ply")));
}

TEST_F(CliTest, BuildMakeHumanRefusesAMissingAssetFolder) {
  const CommandResult result =
      run(cli() + " model build-makehuman --assets " + path("no-such-folder") + " -o " + path("m.npz"));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("no-such-folder"));
  EXPECT_FALSE(fs::exists(path("m.npz")));
}

TEST_F(CliTest, PoseBodyExampleWritesAPosedBody) {
  const CommandResult result = run(std::string("'") + HUMANFIT_TEST_POSE_BODY + "' " + path("posed.ply"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const TriangleMesh posed = readMesh(path("posed.ply"));
  const BodyModel model = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  ASSERT_EQ(posed.numVertices(), model.numVertices());
  // The example lifts the left thigh forwards and bends the knee: the left foot's skin
  // moves forwards (+Z) and up relative to the rest pose.
  const BodyState<double> rest = evaluateBody(model, BodyParameters::restPose(model));
  double moved_forward = 0;
  int counted = 0;
  const int foot = model.jointIndex("foot_l");
  for (int i = 0; i < model.numVertices(); ++i) {
    if (model.skinning_weights.coeff(i, foot) > 0.9) {
      moved_forward += posed.vertices(i, 2) - rest.vertices(i, 2);
      ++counted;
    }
  }
  ASSERT_GT(counted, 10);
  EXPECT_GT(moved_forward / counted, 0.05);
}

}  // namespace
}  // namespace humanfit
