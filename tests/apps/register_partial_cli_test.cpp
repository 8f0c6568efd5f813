// `humanfit register` on scans a real user has that are not whole-body scans: one depth view
// (found partial by its normals, no spectral stage, judged on what it saw), the same view
// declared whole (--whole), and a cloud with scattered outliers, whose error figures are
// over the points preprocessing kept, with the set-aside count beside them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_test_fixture.h"
#include "register_cli_support.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/core/mesh_io.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "run_command.h"
#include "test_support/default_model_test.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

using testing::readJson;
using testing::registerCommand;
const BodyModel& defaultModel() { return testing::registerTestModel(); }

// One 640x480 depth view from the front of a random body, 2 mm noise: the scan of
// `humanfit simulate --random-pose 4 --partial --noise-mm 2` (12,206 points).
VirtualScan frontView() {
  VirtualScanOptions options;
  options.mode = ScanMode::DepthViews;
  options.partial = true;
  options.noise_mm = 2.0;
  return virtualScanOfBody(defaultModel(), randomPlausibleBody(defaultModel(), 4), options);
}

// Mean distance of the registered vertices the view saw to their true positions.
double seenVertexError(const VirtualScan& scan, const std::string& registered_path) {
  Triangles faces;
  const PointCloud registered = readPointCloud(registered_path, faces);
  double sum = 0.0;
  const std::vector<int> seen = scan.seenSurfaceVertices();
  for (int v : seen) sum += (registered.points.row(v) - scan.surface.vertices.row(v)).norm();
  return sum / static_cast<double>(seen.size());
}

class RegisterPartialCliTest : public CliTestFixture {
 protected:
  void SetUp() override { HUMANFIT_SKIP_WITHOUT_DEFAULT_MODEL(); }
};

TEST_F(RegisterPartialCliTest, ASingleViewIsFoundPartialAndRegisteredWhereItSees) {
  const VirtualScan scan = frontView();
  writePointCloud(scan.cloud, path("view.ply"));
  const CommandResult result = run(registerCommand("'" + path("view.ply") + "' -o '" + path("out") + "' --up +Y"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json report = readJson(path("out/report.json"));
  EXPECT_TRUE(report.at("partial").at("partial").get<bool>());
  EXPECT_THAT(report.at("partial").at("reason").get<std::string>(), HasSubstr("one-sided"));
  EXPECT_GT(report.at("partial").at("normal_mean").get<double>(), 0.4);
  bool spectral_skipped = false;
  for (const nlohmann::json& stage : report.at("stages")) {
    if (stage.at("name") == "spectral") {
      spectral_skipped = stage.at("detail").get<std::string>().find("skipped") != std::string::npos;
    }
  }
  EXPECT_TRUE(spectral_skipped) << report.at("stages").dump();
  EXPECT_FALSE(report.contains("symmetry"));
  const double error = seenVertexError(scan, path("out/registered.ply"));
  std::cout << scan.numPoints() << " points; seen vertices " << 1000 * error << " mm from the truth; "
            << report.at("self_check").at("status") << "\n";
  // Measured 5.0 mm (self-check ok) in 24 s on two loaded cores; the issue asks under 6 mm.
  EXPECT_LT(error, 0.006);
  EXPECT_EQ(report.at("status"), "ok") << report.at("self_check").dump();
}

TEST_F(RegisterPartialCliTest, WholeKeepsTheSpectralStageOnAView) {
  const VirtualScan scan = frontView();
  writePointCloud(scan.cloud, path("view.ply"));
  const CommandResult result =
      run(registerCommand("'" + path("view.ply") + "' -o '" + path("out") + "' --whole --no-refine"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json report = readJson(path("out/report.json"));
  EXPECT_FALSE(report.at("partial").at("partial").get<bool>());
  EXPECT_THAT(report.at("partial").at("reason").get<std::string>(), HasSubstr("given as whole"));
  EXPECT_TRUE(report.contains("symmetry"));  // the spectral map ran
  // Each hand/foot labelling's functional-map energy, which chose the labelling.
  const auto energies = report.at("symmetry").at("labelling_energies").get<std::vector<double>>();
  ASSERT_EQ(energies.size(), 4u);
  for (double energy : energies) EXPECT_GT(energy, 0);
  const CommandResult both =
      run(registerCommand("'" + path("view.ply") + "' -o '" + path("out2") + "' --whole --partial"));
  EXPECT_NE(both.exit_code, 0);
  EXPECT_THAT(both.output, HasSubstr("excludes"));
}

TEST_F(RegisterPartialCliTest, DistancesAreOverTheKeptPointsWithTheSetAsideCountBeside) {
  VirtualScanOptions options;
  options.num_points = 5000;
  options.noise_mm = 2.0;
  options.outlier_fraction = 0.1;
  options.seed = 8;
  const VirtualScan scan = virtualScanOfBody(defaultModel(), randomPlausibleBody(defaultModel(), 8), options);
  writePointCloud(scan.cloud, path("cloud.ply"));
  const CommandResult result = run(registerCommand("'" + path("cloud.ply") + "' -o '" + path("out") + "' --no-refine"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json errors = readJson(path("out/report.json")).at("errors");
  const int set_aside = errors.at("set_aside_points").get<int>();
  const nlohmann::json& kept = errors.at("scan_to_registered");
  const nlohmann::json& all = errors.at("all_input_points_to_registered");
  std::cout << set_aside << " of " << scan.numPoints() << " points set aside; kept mean "
            << 1000 * kept.at("mean").get<double>() << " mm, all " << 1000 * all.at("mean").get<double>() << " mm\n";
  // Most of the 500 scattered outliers are small components, set aside by preprocessing
  // (measured 485; kept points 1.8 mm from the result, every input point 31 mm).
  EXPECT_GT(set_aside, 300);
  EXPECT_EQ(kept.at("points").get<int>() + set_aside, scan.numPoints());
  EXPECT_EQ(all.at("points").get<int>(), scan.numPoints());
  EXPECT_LT(kept.at("mean").get<double>(), 0.01);
  EXPECT_GT(all.at("mean").get<double>(), 3 * kept.at("mean").get<double>());
  EXPECT_THAT(result.output, HasSubstr("points kept (" + std::to_string(set_aside) + " set aside)"));
}

}  // namespace
}  // namespace humanfit
