// End-to-end tests of `humanfit render`: a mesh from two views at a given size, a point
// cloud, a mesh coloured by its distance to another (a ball inside a ball 5 mm larger
// renders half red, half blue at --red-mm 10), and bad arguments refused.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_test_fixture.h"
#include "humanfit/core/mesh_io.h"
#include "humanfit/render/png_io.h"
#include "run_command.h"
#include "spectral/test_meshes.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

std::string renderCommand(const std::string& arguments) {
  return std::string("'") + HUMANFIT_TEST_CLI + "' render " + arguments;
}

// A ball of `radius` metres, 2562 vertices.
TriangleMesh ball(double radius) {
  TriangleMesh mesh = test::icosphere(4);
  mesh.vertices *= radius;
  return mesh;
}

// Pixels that are not the white background.
int drawnPixels(const Image& image, int x0, int x1) {
  int drawn = 0;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = x0; x < x1; ++x) drawn += image.at(x, y) != (Rgb{255, 255, 255});
  }
  return drawn;
}

using RenderCliTest = CliTestFixture;

TEST_F(RenderCliTest, DrawsAMeshFromTheGivenViewsAtTheGivenSize) {
  writeMesh(ball(0.1), path("ball.ply"));
  const CommandResult result =
      run(renderCommand("'" + path("ball.ply") + "' -o '" + path("ball.png") + "' --views front,top --size 200x120"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("(200x120 pixels"));
  const Image image = readPng(path("ball.png"));
  ASSERT_EQ(image.width(), 200);
  ASSERT_EQ(image.height(), 120);
  // Both halves hold the same disc (plus a label); the title's ink is in the top rows.
  const int left = drawnPixels(image, 0, 100), right = drawnPixels(image, 100, 200);
  EXPECT_GT(left, 2000);
  EXPECT_NEAR(left, right, 0.05 * left);
}

TEST_F(RenderCliTest, DrawsAPointCloud) {
  PointCloud cloud;
  cloud.points = ball(0.1).vertices;
  writePointCloud(cloud, path("ball.xyz"));
  ASSERT_EQ(run(renderCommand("'" + path("ball.xyz") + "' -o '" + path("cloud.png") + "' --views front")).exit_code, 0);
  const Image image = readPng(path("cloud.png"));
  EXPECT_EQ(image.width(), 240);  // the default: 240 per view by 480
  EXPECT_EQ(image.height(), 480);
  // The discs touch: the cloud covers most of its disc (radius: the picture's scale times 0.1).
  EXPECT_GT(drawnPixels(image, 0, 240), 0.8 * M_PI * 100 * 100);
}

TEST_F(RenderCliTest, ColoursByDistanceToAnotherShape) {
  writeMesh(ball(0.1), path("inner.ply"));
  writeMesh(ball(0.105), path("outer.ply"));
  const CommandResult result =
      run(renderCommand("'" + path("inner.ply") + "' -o '" + path("distance.png") + "' --color-by distance --to '" +
                        path("outer.ply") + "' --views front --size 300x300"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const Image image = readPng(path("distance.png"));
  // 5 mm of 10: every vertex half red, half blue (shaded alike), so red and blue are equal.
  int purple = 0, drawn = 0;
  for (int y = 40; y < 260; ++y) {
    for (int x = 0; x < 300; ++x) {
      const Rgb p = image.at(x, y);
      if (p == Rgb{255, 255, 255} || p.g != 0) continue;
      ++drawn;
      purple += std::abs(int(p.r) - int(p.b)) <= 2 + p.b / 20;
    }
  }
  EXPECT_GT(drawn, 10000);
  EXPECT_GT(purple, 0.95 * drawn);
}

TEST_F(RenderCliTest, RefusesBadArguments) {
  writeMesh(ball(0.1), path("ball.ply"));
  const std::string base = "'" + path("ball.ply") + "' -o '" + path("out.png") + "' ";
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"--color-by distance", "--color-by distance needs --to OTHER"},
      {"--color-by height --to '" + path("ball.ply") + "'", "--color-by 'height' is not known"},
      {"--size 300", "--size '300': give WIDTHxHEIGHT in pixels"},
      {"--size 20x20", "too small for 3 panels"},
      {"--views front,left", "unknown view 'left'"},
  };
  for (const auto& [arguments, message] : refused) {
    const CommandResult bad = run(renderCommand(base + arguments));
    EXPECT_NE(bad.exit_code, 0) << arguments;
    EXPECT_THAT(bad.output, HasSubstr(message)) << arguments;
  }
}

}  // namespace
}  // namespace humanfit
