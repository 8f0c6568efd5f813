// End-to-end tests of the humanfit program and the pose_body example: exit codes,
// messages, and the meshes they write checked against the library.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/pose_io.h"
#include "humanfit/core/mesh_io.h"
#include "cli_test_fixture.h"
#include "run_command.h"

namespace humanfit {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class CliTest : public CliTestFixture {
 protected:
  static std::string cli() { return std::string("'") + HUMANFIT_TEST_CLI + "'"; }
};

TEST_F(CliTest, HelpListsSubcommands) {
  const CommandResult result = run(cli() + " model --help");
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("info"));
  EXPECT_THAT(result.output, HasSubstr("pose"));
  EXPECT_THAT(result.output, HasSubstr("build-makehuman"));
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
  result = run(cli() + " model pose --shape " + std::string(200, '1') + " -o " + path("body.ply"));
  EXPECT_NE(result.exit_code, 0);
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
