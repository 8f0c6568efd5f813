// End-to-end tests of `humanfit fit` and of examples/fit_scan: a virtual scan of a random
// plausible body (randomPlausibleBody seed 11; 3000 uniform surface samples, 2 mm noise,
// scanner seed 11) fitted from the rest pose; the output files, the accuracy against the
// ground truth (the vertex and residual bounds of tests/fitting/fitter_test.cpp), --config
// (wrong JSON types included), --landmarks and --partial (a single depth view), the
// preview and --no-preview, and bad input that is refused with a clear message and no
// output folder.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/pose_io.h"
#include "humanfit/core/mesh_io.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "preview_pixels.h"
#include "run_command.h"
#include "test_support/default_model_test.h"
#include "test_support/temporary_directory.h"

namespace humanfit {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// The bounds of the fitter's own test (fitter_test.cpp) on its mean vertex error and mean
// scan-to-fit distance: 6 mm (measured here 3.5 mm, fit_scan 3.2 mm, the outlier scan
// 3.4 mm) and 2.5 mm (measured 1.6 mm; 2 mm noise: mean |N(0, 2 mm)| is 1.6 mm). The joints of this
// body come out 5.2 mm off (fitter_test's body: 2.3 mm, bound 4 mm): 8 mm leaves room for
// compiler differences.
constexpr double kVertexBound = 0.006;
constexpr double kJointBound = 0.008;
constexpr double kResidualBound = 0.0025;

const BodyModel& defaultModel() {
  static const BodyModel model = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  return model;
}

std::string fitCommand(const std::string& scan, const std::string& output, const std::string& extra = "") {
  return std::string("'") + HUMANFIT_TEST_CLI + "' fit '" + scan + "' -o '" + output + "' --model '" +
         HUMANFIT_TEST_DEFAULT_MODEL + "' " + extra;
}

nlohmann::json readJson(const std::string& path) {
  std::ifstream file(path);
  return nlohmann::json::parse(file);
}

void writeText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

struct SimulatedScan {
  BodyParameters truth;
  Points points;
};

const SimulatedScan& simulatedScan() {
  static const SimulatedScan scan = [] {
    SimulatedScan result;
    result.truth = randomPlausibleBody(defaultModel(), 11);
    VirtualScanOptions options;
    options.num_points = 3000;
    options.noise_mm = 2.0;
    options.seed = 11;
    result.points = virtualScanOfBody(defaultModel(), result.truth, options).cloud.points;
    return result;
  }();
  return scan;
}

// Writes the simulated scan (as double PLY) to `path`, scaled by `scale`.
void writeScan(const std::string& path, double scale = 1.0) {
  PointCloud cloud;
  cloud.points = scale * simulatedScan().points;
  MeshWriteOptions options;
  options.ply_value_type = PlyValueType::Float64;
  writePointCloud(cloud, path, options);
}

// Writes a scan of the simulated body with 10% outliers (`points` in all, 2 mm noise,
// scanner seed `seed`), scaled by `scale`.
void writeScanWithOutliers(const std::string& path, int points, uint64_t seed, double scale = 1.0) {
  VirtualScanOptions options;
  options.num_points = points;
  options.noise_mm = 2.0;
  options.outlier_fraction = 0.1;
  options.seed = seed;
  PointCloud cloud;
  cloud.points = scale * virtualScanOfBody(defaultModel(), simulatedScan().truth, options).cloud.points;
  writePointCloud(cloud, path);
}

BodyParameters parametersFromJson(const nlohmann::json& params) {
  BodyParameters parameters = BodyParameters::restPose(defaultModel());
  const std::vector<double> shape = params.at("shape").get<std::vector<double>>();
  parameters.shape = Eigen::Map<const Eigen::VectorXd>(shape.data(), static_cast<Eigen::Index>(shape.size()));
  parameters.pose = parsePoseJson(defaultModel(), params.at("pose").dump(), "params.json pose");
  const std::vector<double> translation = params.at("translation").get<std::vector<double>>();
  parameters.translation = Eigen::Vector3d(translation.at(0), translation.at(1), translation.at(2));
  parameters.scale = params.at("scale").get<double>();
  return parameters;
}

using FitCliTest = testing::DefaultModelTest;

TEST_F(FitCliTest, FitsAVirtualScanWithinTheFittersBoundsAndWritesEveryFile) {
  testing::TemporaryDirectory folder("humanfit_fit_cli");
  writeScan(folder.file("scan.ply"));
  const std::string output = folder.file("out/nested");  // created with its parent
  const CommandResult result = run(fitCommand(folder.file("scan.ply"), output));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("stage pose+shape"));
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(output))
    names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_THAT(names, ElementsAre("fitted.ply", "params.json", "preview.png", "report.json", "residuals.ply"));

  // params.json: 52 joints by name, in the model's order; 10 betas; scale 1 (not fitted).
  const nlohmann::json params = readJson(output + "/params.json");
  ASSERT_EQ(params.at("pose").size(), 52u);
  for (const std::string& joint : defaultModel().joint_names) EXPECT_TRUE(params.at("pose").contains(joint)) << joint;
  EXPECT_EQ(params.at("shape").size(), 10u);
  EXPECT_EQ(params.at("scale").get<double>(), 1.0);

  // Accuracy against the ground truth, from params.json and from fitted.ply.
  const BodyModel& model = defaultModel();
  const BodyParameters fitted_parameters = parametersFromJson(params);
  const BodyState<double> expected = evaluateBody(model, simulatedScan().truth);
  const BodyState<double> fitted = evaluateBody(model, fitted_parameters);
  const TriangleMesh fitted_mesh = readMesh(output + "/fitted.ply");
  ASSERT_EQ(fitted_mesh.numVertices(), model.numVertices());
  EXPECT_EQ(fitted_mesh.faces, model.faces);
  EXPECT_LT((fitted_mesh.vertices - fitted.vertices).cwiseAbs().maxCoeff(), 1e-5);  // float PLY vs params.json
  const double vertex_error = (fitted_mesh.vertices - expected.vertices).rowwise().norm().mean();
  const double joint_error = (fitted.posed_joints - expected.posed_joints).rowwise().norm().mean();
  std::cout << "vertex error " << 1000 * vertex_error << " mm, joint error " << 1000 * joint_error << " mm\n";
  EXPECT_LT(vertex_error, kVertexBound);
  EXPECT_LT(joint_error, kJointBound);

  // residuals.ply: every scan point with its distance, coloured blue (0) to red (>= 2 cm).
  const PointCloud residuals = readPointCloud(output + "/residuals.ply");
  ASSERT_EQ(residuals.numPoints(), simulatedScan().points.rows());
  ASSERT_EQ(residuals.scalars.count("distance"), 1u);
  const Eigen::VectorXd& distance = residuals.scalars.at("distance");
  std::cout << "mean scan-to-fit distance " << 1000 * distance.mean() << " mm\n";
  EXPECT_LT(distance.mean(), kResidualBound);
  EXPECT_GE(distance.minCoeff(), 0.0);
  ASSERT_TRUE(residuals.hasColors());
  for (Eigen::Index i = 0; i < residuals.numPoints(); ++i) {
    const double red = 255.0 * std::min(1.0, distance[i] / 0.02);
    ASSERT_NEAR(residuals.colors(i, 0), red, 1.0) << "point " << i;
    ASSERT_EQ(residuals.colors(i, 1), 0) << "point " << i;
    ASSERT_NEAR(residuals.colors(i, 2), 255.0 - red, 1.0) << "point " << i;
  }

  // report.json: the default stages with costs that did not rise (the fingers stage holds
  // both hands of this 4000-point scan and says so), and the statistics.
  const nlohmann::json report = readJson(output + "/report.json");
  ASSERT_EQ(report.at("stages").size(), 4u);
  EXPECT_EQ(report["stages"][3].at("name"), "fingers");
  EXPECT_EQ(report["stages"][3].at("iterations"), 0);
  EXPECT_THAT(report["stages"][3].at("detail").get<std::string>(), HasSubstr("hand_l held"));
  const std::vector<std::string> stage_names = {"rigid", "pose", "pose+shape"};
  for (size_t n = 0; n < 3; ++n) {
    const nlohmann::json& stage = report["stages"][n];
    EXPECT_EQ(stage.at("name"), stage_names[n]);
    EXPECT_LE(stage.at("final_cost").get<double>(), stage.at("initial_cost").get<double>());
    EXPECT_GE(stage.at("iterations").get<int>(), 1);
    EXPECT_GT(stage.at("seconds").get<double>(), 0.0);
  }
  EXPECT_NEAR(report.at("residuals").at("mean").get<double>(), distance.mean(), 1e-6);
  EXPECT_EQ(report.at("residuals").at("points").get<int>(), residuals.numPoints());
  EXPECT_LE(report["residuals"]["median"].get<double>(), report["residuals"]["p90"].get<double>());
  EXPECT_NEAR(report["residuals"]["max"].get<double>(), distance.maxCoeff(), 1e-6);

  // preview.png: the picture report.json describes; the scan grey, the fit (3.5 mm from the
  // truth) mostly blue in every view (measured 86% on a 3000-point cloud: where its points
  // lie more than 2 cm apart the fit is measured to the nearest one and shows red), no
  // landmarks given so none marked.
  const Image preview = readPng(output + "/preview.png");
  EXPECT_EQ(preview.width(), 960);
  EXPECT_EQ(preview.height(), 440);
  const nlohmann::json& cost = report.at("preview");
  EXPECT_EQ(cost.at("file"), "preview.png");
  EXPECT_EQ(cost.at("width"), 960);
  EXPECT_EQ(cost.at("bytes").get<std::uintmax_t>(), std::filesystem::file_size(output + "/preview.png"));
  EXPECT_GT(cost.at("seconds").get<double>(), 0.0);
  std::cout << "preview " << cost.at("bytes") << " bytes in " << cost.at("seconds") << " s\n";
  EXPECT_EQ(expectGreyScanAndBlueResult(preview, 0.8), (std::vector<int>{0, 0, 0}));
  EXPECT_THAT(result.output, ::testing::ContainsRegex("preview.png \\([0-9.]+ s\\)"));
}

TEST_F(FitCliTest, ConfigReplacesTheStagesAndLandmarksAreAccepted) {
  testing::TemporaryDirectory folder("humanfit_fit_cli");
  writeScan(folder.file("scan.ply"));
  writeText(folder.file("config.json"),
            R"({"stages": [{"name": "only-rigid", "iterations": 2, "refresh_every": 1}], "num_shape": 4})");
  // Two landmarks at the true positions of model vertices 0 and 100.
  const Points truth_vertices = evaluateBody(defaultModel(), simulatedScan().truth).vertices;
  nlohmann::json landmarks;
  for (int vertex : {0, 100}) {
    landmarks[std::to_string(vertex)] = {truth_vertices(vertex, 0), truth_vertices(vertex, 1),
                                         truth_vertices(vertex, 2)};
  }
  writeText(folder.file("landmarks.json"), landmarks.dump());
  const CommandResult result = run(fitCommand(folder.file("scan.ply"), folder.file("out"),
                                              "--config '" + folder.file("config.json") + "' --landmarks '" +
                                                  folder.file("landmarks.json") + "' --no-preview"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json report = readJson(folder.file("out/report.json"));
  EXPECT_FALSE(std::filesystem::exists(folder.file("out/preview.png")));
  EXPECT_TRUE(report.at("preview").at("file").is_null());
  EXPECT_EQ(report["preview"].at("reason"), "turned off");
  ASSERT_EQ(report.at("stages").size(), 1u);
  EXPECT_EQ(report["stages"][0].at("name"), "only-rigid");
  EXPECT_LE(report["stages"][0].at("iterations").get<int>(), 2);
  EXPECT_EQ(readJson(folder.file("out/params.json")).at("shape").size(), 4u);
}

TEST_F(FitCliTest, ConfigFitScaleOutliersAndStagesTakeEffect) {
  // The scan 8% larger than the body, with 10% outliers; a short rigid-only schedule.
  testing::TemporaryDirectory folder("humanfit_fit_cli");
  writeScanWithOutliers(folder.file("scan.ply"), 2000, 12, 1.08);
  const std::string stages = R"("stages": [{"name": "scale", "iterations": 6, "refresh_every": 2}])";
  writeText(folder.file("scaled.json"), "{" + stages + R"(, "fit_scale": true, "outliers": true, "num_shape": 2})");
  writeText(folder.file("plain.json"), "{" + stages + "}");
  for (const std::string name : {"scaled", "plain"}) {
    const CommandResult result =
        run(fitCommand(folder.file("scan.ply"), folder.file(name), "--config '" + folder.file(name + ".json") + "'"));
    ASSERT_EQ(result.exit_code, 0) << result.output;
  }
  const nlohmann::json scaled = readJson(folder.file("scaled/params.json"));
  const nlohmann::json scaled_report = readJson(folder.file("scaled/report.json"));
  const nlohmann::json plain = readJson(folder.file("plain/params.json"));
  const nlohmann::json plain_report = readJson(folder.file("plain/report.json"));
  std::cout << "scale " << scaled.at("scale") << " fitted, " << plain.at("scale") << " not; isolated points "
            << scaled_report.at("isolated_points") << " / " << plain_report.at("isolated_points") << "\n";
  // fit_scale: measured 1.066 (rigid stages fit the mean shape to another body, so the
  // scale makes up part of the difference); without it the scale stays 1.
  EXPECT_NEAR(scaled.at("scale").get<double>(), 1.08, 0.03);
  EXPECT_EQ(plain.at("scale").get<double>(), 1.0);
  // outliers: 179 of the 200 set aside (the others lie near the body, as in the test below).
  EXPECT_GT(scaled_report.at("isolated_points").get<int>(), 140);
  EXPECT_EQ(plain_report.at("isolated_points").get<int>(), 0);
  EXPECT_EQ(scaled.at("shape").size(), 2u);  // num_shape
  EXPECT_EQ(plain.at("shape").size(), 10u);
  for (const nlohmann::json* report : {&scaled_report, &plain_report}) {
    ASSERT_EQ(report->at("stages").size(), 1u);
    EXPECT_EQ(report->at("stages")[0].at("name"), "scale");
    EXPECT_LE(report->at("stages")[0].at("iterations").get<int>(), 6);
  }
}

TEST_F(FitCliTest, ConfigOutliersIsolationFactorTakesEffect) {
  // The 10% outlier scan of the test above, one short rigid stage: a point is isolated when
  // its neighbours lie farther than the factor times the scan's median spacing.
  testing::TemporaryDirectory folder("humanfit_fit_cli");
  writeScanWithOutliers(folder.file("scan.ply"), 2000, 12);
  const std::string stages = R"("stages": [{"name": "rigid", "iterations": 1, "refresh_every": 1}], "outliers": true)";
  writeText(folder.file("default.json"), "{" + stages + "}");
  writeText(folder.file("lenient.json"), "{" + stages + R"(, "outliers_isolation_factor": 1000})");
  std::map<std::string, int> isolated;
  for (const std::string name : {"default", "lenient"}) {
    const CommandResult result =
        run(fitCommand(folder.file("scan.ply"), folder.file(name), "--config '" + folder.file(name + ".json") + "'"));
    ASSERT_EQ(result.exit_code, 0) << result.output;
    isolated[name] = readJson(folder.file(name + "/report.json")).at("isolated_points").get<int>();
  }
  std::cout << "isolated points " << isolated["default"] << " at the default factor, " << isolated["lenient"]
            << " at 1000\n";
  // Measured 179 (of 200 outliers) and 0.
  EXPECT_GT(isolated["default"], 140);
  EXPECT_LT(isolated["lenient"], 10);
}

TEST_F(FitCliTest, OutliersFlagSetsIsolatedPointsAsideAndReportsThem) {
  testing::TemporaryDirectory folder("humanfit_fit_cli");
  writeScanWithOutliers(folder.file("scan.ply"), 3000, 11);
  const CommandResult result = run(fitCommand(folder.file("scan.ply"), folder.file("out"), "--outliers"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json report = readJson(folder.file("out/report.json"));
  // 300 scattered outliers: most are isolated (the rest lie close to the body).
  EXPECT_GT(report.at("isolated_points").get<int>(), 240);
  EXPECT_LT(report.at("isolated_points").get<int>(), 320);
  EXPECT_EQ(report.at("residuals").at("points").get<int>(), 3000);
  const BodyParameters fitted = parametersFromJson(readJson(folder.file("out/params.json")));
  const Points expected = evaluateBody(defaultModel(), simulatedScan().truth).vertices;
  const double vertex_error = (posedMesh(defaultModel(), fitted).vertices - expected).rowwise().norm().mean();
  std::cout << "vertex error with 10% outliers " << 1000 * vertex_error << " mm\n";
  EXPECT_LT(vertex_error, kVertexBound);
}

// A single depth view (as `humanfit simulate --partial`) of the simulated body: 240 x 180
// rays, 2 mm noise, scanner seed 11.
VirtualScan partialScan() {
  VirtualScanOptions options;
  options.mode = ScanMode::DepthViews;
  options.partial = true;
  options.image_width = 240;
  options.image_height = 180;
  options.noise_mm = 2.0;
  options.seed = 11;
  return virtualScanOfBody(defaultModel(), simulatedScan().truth, options);
}

TEST_F(FitCliTest, PartialFitsASingleDepthViewOnTheSurfaceItSees) {
  testing::TemporaryDirectory folder("humanfit_fit_cli");
  const VirtualScan scan = partialScan();
  writePointCloud(scan.cloud, folder.file("scan.ply"));
  const CommandResult result = run(fitCommand(folder.file("scan.ply"), folder.file("out"), "--partial"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const BodyParameters fitted = parametersFromJson(readJson(folder.file("out/params.json")));
  const Points fitted_vertices = posedMesh(defaultModel(), fitted).vertices;
  const std::vector<int> seen = scan.seenSurfaceVertices();
  ASSERT_GT(seen.size(), 1000u);
  double seen_error = 0.0;
  for (int v : seen) seen_error += (fitted_vertices.row(v) - scan.surface.vertices.row(v)).norm();
  seen_error /= static_cast<double>(seen.size());
  const nlohmann::json report = readJson(folder.file("out/report.json"));
  const double residual = report.at("residuals").at("mean").get<double>();
  std::cout << scan.numPoints() << " points, " << seen.size() << " seen vertices: error there " << 1000 * seen_error
            << " mm, mean residual " << 1000 * residual << " mm\n";
  // Measured 2.9 mm over the 5925 seen vertices and 1.3 mm: the whole-scan bounds hold on
  // the side the view sees.
  EXPECT_LT(seen_error, kVertexBound);
  EXPECT_LT(residual, kResidualBound);
  EXPECT_EQ(report.at("residuals").at("points").get<int>(), scan.numPoints());
}

TEST_F(FitCliTest, PartialDropsTheModelToScanTerm) {
  // One short rigid stage without --partial, with it, and with the config key "partial"
  // instead: the back of the body, which the view does not see, adds a model-to-scan cost
  // only without them.
  testing::TemporaryDirectory folder("humanfit_fit_cli");
  writePointCloud(partialScan().cloud, folder.file("scan.ply"));
  const std::string stages = R"("stages": [{"name": "rigid", "iterations": 1, "refresh_every": 1}])";
  writeText(folder.file("config.json"), "{" + stages + "}");
  writeText(folder.file("partial.json"), "{" + stages + R"(, "partial": true})");
  std::vector<double> initial_cost;
  for (const std::string& extra :
       {"--config '" + folder.file("config.json") + "'", "--config '" + folder.file("config.json") + "' --partial",
        "--config '" + folder.file("partial.json") + "'"}) {
    const std::string output = folder.file("out" + std::to_string(initial_cost.size()));
    const CommandResult result = run(fitCommand(folder.file("scan.ply"), output, extra));
    ASSERT_EQ(result.exit_code, 0) << result.output;
    initial_cost.push_back(readJson(output + "/report.json").at("stages").at(0).at("initial_cost").get<double>());
  }
  std::cout << "initial cost " << initial_cost[0] << " without --partial, " << initial_cost[1] << " with, "
            << initial_cost[2] << " with the config key\n";
  // Measured 1.88 with, 2.49 without (the same stage, the same scan).
  EXPECT_LT(initial_cost[1], 0.85 * initial_cost[0]);
  EXPECT_NEAR(initial_cost[2], initial_cost[1], 1e-6 * initial_cost[1]);
}

// Runs `humanfit fit` on input that must be refused; returns its output after checking it
// failed and left no output folder.
std::string refusedFitOutput(const testing::TemporaryDirectory& folder, const std::string& scan,
                             const std::string& extra = "") {
  const std::string output = folder.file("out");
  const CommandResult result = run(fitCommand(scan, output, extra));
  EXPECT_NE(result.exit_code, 0) << result.output;
  EXPECT_FALSE(std::filesystem::exists(output)) << result.output;
  return result.output;
}

TEST_F(FitCliTest, RefusesBadInputWithAClearMessageAndWritesNothing) {
  testing::TemporaryDirectory folder("humanfit_fit_cli");
  writeText(folder.file("empty.ply"),
            "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
            "property float z\nend_header\n");
  EXPECT_THAT(refusedFitOutput(folder, folder.file("empty.ply")), HasSubstr("empty.ply: has no vertices"));

  writeText(folder.file("nan.xyz"), "0 0 0\n0 1 0\n1 0 0\n0 nan 1\n");
  EXPECT_THAT(refusedFitOutput(folder, folder.file("nan.xyz")), HasSubstr("vertex 3 has a non-finite coordinate"));

  writeScan(folder.file("huge.ply"), 1000.0);  // millimetres given as metres
  EXPECT_THAT(refusedFitOutput(folder, folder.file("huge.ply")), HasSubstr("times as tall as the model"));

  writeScan(folder.file("scan.ply"));
  const std::string missing = std::to_string(defaultModel().numVertices());
  writeText(folder.file("landmarks.json"), "{\"12\": [0, 1, 0], \"" + missing + "\": [0, 0, 0]}");
  EXPECT_THAT(refusedFitOutput(folder, folder.file("scan.ply"), "--landmarks '" + folder.file("landmarks.json") + "'"),
              HasSubstr("landmarks.json: landmark vertex " + missing + " does not exist"));

  writeText(folder.file("config.json"), R"({"num_shapes": 5})");
  EXPECT_THAT(refusedFitOutput(folder, folder.file("scan.ply"), "--config '" + folder.file("config.json") + "'"),
              HasSubstr("config.json: unknown key 'num_shapes'"));
  writeText(folder.file("config.json"), R"({"scan_to_model": {"loss": "cauchy", "sigma": 0.01}})");
  EXPECT_THAT(refusedFitOutput(folder, folder.file("scan.ply"), "--config '" + folder.file("config.json") + "'"),
              HasSubstr("scan_to_model: unknown key 'sigma'"));
}

TEST_F(FitCliTest, ConfigValuesOfTheWrongJsonTypeAreRefusedNamingTheKey) {
  testing::TemporaryDirectory folder("humanfit_fit_cli");
  writeScan(folder.file("scan.ply"));
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"num_shape": "four"})", R"(config.json: num_shape: expected an integer, got "four")"},
      {R"({"num_shape": 4.5})", "config.json: num_shape: expected an integer, got 4.5"},
      {R"({"fit_scale": 1})", "config.json: fit_scale: expected true or false, got 1"},
      {R"({"distance_scale": "1cm"})", R"(config.json: distance_scale: expected a number, got "1cm")"},
      {R"({"stiff_joint_prefixes": "hand"})",
       R"(config.json: stiff_joint_prefixes: expected a list of strings, got "hand")"},
      {R"({"stiff_joint_prefixes": ["hand", 2]})", R"(expected a list of strings, got ["hand",2])"},
      {R"({"scan_to_model": {"loss": 3}})", "config.json: scan_to_model.loss: expected a string, got 3"},
      {R"({"scan_to_model": {"loss": "quadratic-ish"}})",
       "config.json: scan_to_model.loss: unknown robust loss 'quadratic-ish'; valid names: least-squares"},
      {R"({"landmarks": [1]})", "config.json: landmarks: expected an object, got [1]"},
      {R"({"stages": {"name": "rigid"}})", "config.json: stages: expected a list of stage objects"},
      {R"({"stages": [{"name": "rigid", "iterations": "ten"}]})",
       R"(config.json: stages[0].iterations: expected an integer, got "ten")"},
      {R"({"stages": [{"fit_pose": "yes"}]})", R"(config.json: stages[0].fit_pose: expected true or false, got "yes")"},
      {"[1, 2]", "config.json: expected a JSON object of FitOptions fields"},
  };
  for (const auto& [config, message] : cases) {
    writeText(folder.file("config.json"), config);
    EXPECT_THAT(refusedFitOutput(folder, folder.file("scan.ply"), "--config '" + folder.file("config.json") + "'"),
                HasSubstr(message))
        << config;
  }
}

using FitScanExampleTest = testing::DefaultModelTest;

TEST_F(FitScanExampleTest, FitsItsRandomBodyWithinTheFittersBound) {
  testing::TemporaryDirectory folder("humanfit_fit_scan");
  const std::string fitted_path = folder.file("fitted.ply");
  const CommandResult result =
      run(std::string("'") + HUMANFIT_TEST_FIT_SCAN + "' '" + HUMANFIT_TEST_DEFAULT_MODEL + "' '" + fitted_path + "'");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  // The example's body, rebuilt here as it documents it (randomPlausibleBody seed 7), and
  // the fitted body it wrote: the error is measured here, not taken from its output.
  const TriangleMesh expected = posedMesh(defaultModel(), randomPlausibleBody(defaultModel(), 7));
  const TriangleMesh fitted = readMesh(fitted_path);
  ASSERT_EQ(fitted.numVertices(), expected.numVertices());
  const double error = (fitted.vertices - expected.vertices).rowwise().norm().mean();
  std::cout << "fit_scan: mean vertex error " << 1000 * error << " mm\n";
  EXPECT_LT(error, kVertexBound);
  // What it prints is that error (float PLY coordinates: micrometres apart).
  std::smatch match;
  ASSERT_TRUE(std::regex_search(result.output, match, std::regex("mean vertex error: ([0-9.eE+-]+) mm")))
      << result.output;
  EXPECT_NEAR(std::stod(match[1]), 1000 * error, 0.01) << result.output;
}

}  // namespace
}  // namespace humanfit
