// End-to-end tests of `humanfit register`: one remeshed scan written in millimetres (the
// unit is detected), its output folder checked file by file against the ground truth
// (preview.png included); a batch whose manifest holds a corrupt file (the others
// register, the failure is reported, index.html lists all three, a rerun resumes what is
// complete and keeps its record in summary.csv); --no-preview; --shard, --init, --initial, --subdivide and --config;
// the register_scan example; and bad arguments refused with a clear message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sched.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli_test_fixture.h"
#include "register_cli_support.h"
#include <Eigen/Geometry>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/pose_io.h"
#include "humanfit/bodymodel/rotation.h"
#include "humanfit/core/mesh_io.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "preview_pixels.h"
#include "run_command.h"
#include "test_support/default_model_test.h"
#include "test_support/file_contents.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

using testing::readJson;
using testing::registerCommand;
const BodyModel& defaultModel() { return testing::registerTestModel(); }

int countLines(const std::string& path) {
  std::ifstream file(path);
  int lines = 0;
  for (std::string line; std::getline(file, line);) ++lines;
  return lines;
}

// "self-check: A ok, B suspect, C failed" from a batch's output.
std::string selfCheckCounts(const std::string& output) {
  const std::size_t start = output.find("self-check: ");
  if (start == std::string::npos) return "";
  const std::size_t end = output.find(';', start);
  return output.substr(start, end == std::string::npos ? std::string::npos : end - start);
}

class RegisterCliTest : public CliTestFixture {
 protected:
  void SetUp() override { HUMANFIT_SKIP_WITHOUT_DEFAULT_MODEL(); }
};

TEST_F(RegisterCliTest, RegistersAMillimetreScanAndWritesEveryOutput) {
  VirtualScanOptions options;
  options.mode = ScanMode::RemeshedSurface;
  options.remesh_vertices = 6000;
  options.noise_mm = 1.0;
  options.seed = 21;
  const VirtualScan scan = virtualScanOfBody(defaultModel(), randomPlausibleBody(defaultModel(), 21), options);
  TriangleMesh millimetres = scan.mesh();
  millimetres.vertices *= 1000.0;
  millimetres.normals.resize(0, 3);
  writeMesh(millimetres, path("scan.ply"));

  const CommandResult result = run(registerCommand("'" + path("scan.ply") + "' -o '" + path("out") + "'"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("wrote registered.ply"));
  for (const char* name :
       {"registered.ply", "fitted.ply", "params.json", "correspondences.txt", "error.ply", "report.json"}) {
    EXPECT_TRUE(fs::exists(path("out/") + name)) << name;
  }
  const nlohmann::json report = readJson(path("out/report.json"));
  EXPECT_EQ(report["status"], "ok");
  EXPECT_NEAR(report["scale"].get<double>(), 0.001, 1e-12);
  // The registration, in the scan's millimetres, against the true body.
  const TriangleMesh registered = readMesh(path("out/registered.ply"));
  ASSERT_EQ(registered.numVertices(), defaultModel().numVertices());
  const double error_mm = (registered.vertices - 1000.0 * scan.surface.vertices).rowwise().norm().mean();
  std::printf("registered vertex error %.2f mm\n", error_mm);
  EXPECT_LT(error_mm, 5.0);
  // One correspondence per scan vertex after the two header lines, faces of the template.
  EXPECT_EQ(countLines(path("out/correspondences.txt")), 2 + scan.numPoints());
  std::ifstream correspondences(path("out/correspondences.txt"));
  std::string line;
  std::getline(correspondences, line);
  std::getline(correspondences, line);
  int vertex = -1, face = -1;
  double b0 = 0, b1 = 0, b2 = 0, distance = -1;
  correspondences >> vertex >> face >> b0 >> b1 >> b2 >> distance;
  EXPECT_EQ(vertex, 0);
  EXPECT_GE(face, 0);
  EXPECT_LT(face, defaultModel().faces.rows());
  EXPECT_NEAR(b0 + b1 + b2, 1.0, 1e-6);
  EXPECT_LT(distance, 10.0);  // millimetres
  EXPECT_EQ(readMesh(path("out/error.ply")).numVertices(), scan.numPoints());
  // preview.png, as report.json describes it: the scan grey with the detected extremities
  // marked (the head, hands and feet face the front camera), the registration blue (it lies
  // on the scan) from every view, the status and distances in the title.
  const Image preview = readPng(path("out/preview.png"));
  EXPECT_EQ(preview.width(), 960);
  EXPECT_EQ(preview.height(), 440);
  const nlohmann::json& cost = report.at("preview");
  EXPECT_EQ(cost.at("bytes").get<std::uintmax_t>(), fs::file_size(path("out/preview.png")));
  std::printf("preview %d bytes in %.3f s of %.1f s\n", cost.at("bytes").get<int>(), cost.at("seconds").get<double>(),
              report.at("seconds").get<double>());
  EXPECT_GT(cost.at("seconds").get<double>(), 0.0);
  EXPECT_THAT(result.output, ::testing::ContainsRegex("preview.png \\([0-9.]+ s\\)"));
  const std::vector<int> landmarks = expectGreyScanAndBlueResult(preview, 0.9);
  EXPECT_GE(landmarks[0], 4 * 7 * 7);  // at least four of the five 7x7 markers from the front
}

TEST_F(RegisterCliTest, BatchRegistersTheGoodScansReportsTheCorruptOneAndResumes) {
  for (int seed : {31, 32}) {
    VirtualScanOptions options;
    options.num_points = 4000;
    options.noise_mm = 1.0;
    options.seed = seed;
    const VirtualScan scan = virtualScanOfBody(defaultModel(), randomPlausibleBody(defaultModel(), seed), options);
    writePointCloud(scan.cloud, path("body" + std::to_string(seed) + ".ply"));
  }
  writeText("broken.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n");
  writeText("list.txt", "# two bodies and a broken file\nbody31.ply\nbroken.ply\n\nbody32.ply\n");
  const std::string command = registerCommand("--manifest '" + path("list.txt") + "' -o '" + path("batch") +
                                              "' --jobs 2 --threads 1 --no-refine");

  const CommandResult first = run(command);
  EXPECT_NE(first.exit_code, 0) << first.output;
  EXPECT_THAT(first.output, HasSubstr("2 registered, 0 resumed (complete before this run), 1 failed"));
  EXPECT_THAT(first.output, HasSubstr("1 of 3 scans failed"));
  EXPECT_THAT(first.output, HasSubstr("registering 3 scans, 2 at once (--jobs), 1 thread each (--threads)"));
  const std::string summary = testing::readFileBytes(path("batch/summary.csv"));
  EXPECT_THAT(summary, HasSubstr("body31.ply"));
  // The broken file's row: status failed, and the reader's message saying what is wrong.
  std::string broken_row;
  std::istringstream rows(summary);
  for (std::string row; std::getline(rows, row);) {
    if (row.find("broken.ply") != std::string::npos) broken_row = row;
  }
  EXPECT_THAT(broken_row, HasSubstr(",failed,"));
  EXPECT_THAT(broken_row, HasSubstr("the 'vertex' element has no 'y' property"));
  EXPECT_TRUE(fs::exists(path("batch/body31/report.json")));
  EXPECT_TRUE(fs::exists(path("batch/body32/registered.ply")));
  EXPECT_FALSE(fs::exists(path("batch/broken/report.json")));
  // index.html: each scan once (its cell; the broken file's path is in its message too),
  // the failed one first, every link to a file that exists.
  const std::string index = testing::readFileBytes(path("batch/index.html"));
  for (const char* scan : {"body31.ply", "broken.ply", "body32.ply"}) {
    const std::string cell = std::string(scan) + "</td>";
    const std::size_t first = index.find(cell);
    EXPECT_NE(first, std::string::npos) << scan;
    EXPECT_EQ(index.find(cell, first + 1), std::string::npos) << scan;
  }
  EXPECT_LT(index.find("broken.ply</td>"), index.find("body31.ply</td>"));
  EXPECT_THAT(index, HasSubstr("job failed: "));
  int links = 0;
  const std::regex link("(href|src)=\"([^\"]*)\"");
  for (auto match = std::sregex_iterator(index.begin(), index.end(), link); match != std::sregex_iterator(); ++match) {
    ++links;
    EXPECT_TRUE(fs::exists(path("batch/") + (*match)[2].str())) << (*match)[2];
  }
  EXPECT_EQ(links, 2 * 4);  // two registered scans: thumbnail (link and image), preview and report

  EXPECT_THAT(summary, HasSubstr(",check,check_reasons,"));
  const std::string checks = selfCheckCounts(first.output);
  EXPECT_THAT(checks, ::testing::MatchesRegex("self-check: [0-2] ok, [0-2] suspect, [0-2] failed"));

  const CommandResult second = run(command);
  EXPECT_NE(second.exit_code, 0);
  EXPECT_THAT(second.output, HasSubstr("0 registered, 2 resumed (complete before this run), 1 failed"));
  // The resumed folders' checks are read back from their reports.
  EXPECT_EQ(selfCheckCounts(second.output), checks);
  // Their rows keep the status, a time and the figures of the first run, and say they were
  // resumed.
  const auto row_of = [](const std::string& csv, const std::string& scan) {
    std::istringstream lines(csv);
    for (std::string row; std::getline(lines, row);) {
      if (row.find(scan) != std::string::npos) return row;
    }
    return std::string();
  };
  const std::string resumed_summary = testing::readFileBytes(path("batch/summary.csv"));
  for (const char* scan : {"body31.ply", "body32.ply"}) {
    const std::string before = row_of(summary, scan), after = row_of(resumed_summary, scan);
    EXPECT_THAT(before, HasSubstr(",registered,")) << before;
    EXPECT_THAT(after, HasSubstr(",registered,")) << after;
    EXPECT_THAT(before, HasSubstr(",no,")) << before;
    EXPECT_THAT(after, HasSubstr(",yes,")) << after;
    EXPECT_THAT(after, ::testing::Not(HasSubstr(",0.000,"))) << after;
    // Past the resumed column: the check, its reasons and the distances, unchanged.
    EXPECT_EQ(after.substr(after.find(",yes,") + 5), before.substr(before.find(",no,") + 4)) << after;
  }
}

TEST_F(RegisterCliTest, AStartTurnedRoundIsFlaggedAndStrictMakesItAnError) {
  VirtualScanOptions options;
  options.mode = ScanMode::RemeshedSurface;
  options.remesh_vertices = 6000;
  options.noise_mm = 1.0;
  options.seed = 41;
  const BodyParameters truth = randomPlausibleBody(defaultModel(), 41);
  const VirtualScan scan = virtualScanOfBody(defaultModel(), truth, options);
  TriangleMesh input = scan.mesh();
  input.normals.resize(0, 3);
  writeMesh(input, path("scan.ply"));
  // The true body turned by half a turn about the vertical: the fit cannot turn it back.
  BodyParameters turned = truth;
  const Eigen::Matrix3d root =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix() * axisAngleToRotation(truth.pose.data());
  const Eigen::AngleAxisd turned_root(root);
  turned.pose.segment<3>(0) = turned_root.angle() * turned_root.axis();
  writeText("turned.json", bodyParametersToJson(defaultModel(), turned).dump());
  // No limb search: the check of the fit from this start is what is tested.
  writeText("config.json", R"({"limb_search": false})");

  const std::string arguments = "'" + path("scan.ply") + "' --initial '" + path("turned.json") +
                                "' --no-refine --config '" + path("config.json") + "'";
  const CommandResult warned = run(registerCommand(arguments + " -o '" + path("out") + "'"));
  ASSERT_EQ(warned.exit_code, 0) << warned.output;
  EXPECT_THAT(warned.output, ::testing::ContainsRegex("warning: the registration is (suspect|failed): .*of the scan is "
                                                      "farther than 20.0 mm from the result"));
  const nlohmann::json report = readJson(path("out/report.json"));
  EXPECT_NE(report["status"], "ok");
  EXPECT_EQ(report["self_check"]["status"], report["status"]);
  EXPECT_FALSE(report["self_check"]["reasons"].empty());
  EXPECT_GT(report["self_check"]["unexplained_scan_fraction"].get<double>(), 0.03);
  EXPECT_EQ(report["chosen_start"], "initial fit");
  const TriangleMesh fitted = readMesh(path("out/fitted.ply"));
  EXPECT_GT((fitted.vertices - scan.surface.vertices).rowwise().norm().mean(), 0.05);  // it is wrong

  const CommandResult strict = run(registerCommand(arguments + " --strict -o '" + path("strict") + "'"));
  EXPECT_NE(strict.exit_code, 0);
  EXPECT_THAT(strict.output, HasSubstr("--strict: the self-check says"));
  EXPECT_TRUE(fs::exists(path("strict/report.json")));  // the outputs are still written
}

// A 3000-point cloud of a random body (scan.ply), and as initial.json that body moved by
// 4 cm with its first two betas off by a standard deviation (115 mm mean vertex error).
struct InitialFitScenario {
  BodyParameters truth, initial;
};
InitialFitScenario writeInitialFitScenario(const std::string& scan, const std::string& initial_json) {
  InitialFitScenario scenario;
  scenario.truth = randomPlausibleBody(defaultModel(), 41);
  VirtualScanOptions options;
  options.num_points = 3000;
  options.noise_mm = 1.0;
  options.seed = 41;
  writePointCloud(virtualScanOfBody(defaultModel(), scenario.truth, options).cloud, scan);
  scenario.initial = scenario.truth;
  scenario.initial.translation += Eigen::Vector3d(0.03, 0.0, -0.025);
  scenario.initial.shape[0] += 1.0;
  scenario.initial.shape[1] -= 1.0;
  std::ofstream(initial_json) << bodyParametersToJson(defaultModel(), scenario.initial).dump();
  return scenario;
}

TEST_F(RegisterCliTest, AnInitialFitReplacesTheSpectralStageAndStartsTheFit) {
  const InitialFitScenario scenario = writeInitialFitScenario(path("scan.ply"), path("initial.json"));
  const CommandResult result = run(registerCommand("'" + path("scan.ply") + "' -o '" + path("out") + "' --initial '" +
                                                   path("initial.json") + "' --no-refine"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json report = readJson(path("out/report.json"));
  EXPECT_EQ(report.at("chosen_start"), "initial fit");
  EXPECT_TRUE(report.at("hypotheses").empty());
  EXPECT_FALSE(report.contains("symmetry"));  // no spectral map was made
  // The fit (no refinement) undoes the start's error: measured 4.1 mm, 8 mm leaves room
  // for compiler differences.
  const Points expected = posedMesh(defaultModel(), scenario.truth).vertices;
  const double start_error = (posedMesh(defaultModel(), scenario.initial).vertices - expected).rowwise().norm().mean();
  const double fit_error = (readMesh(path("out/fitted.ply")).vertices - expected).rowwise().norm().mean();
  std::printf("initial %.1f mm, fitted %.1f mm from the truth\n", 1000 * start_error, 1000 * fit_error);
  EXPECT_GT(start_error, 0.03);
  EXPECT_LT(fit_error, 0.008);
}

TEST_F(RegisterCliTest, ConfigSectionsTakeEffectAndWrongTypesAreRefused) {
  writeInitialFitScenario(path("scan.ply"), path("initial.json"));
  const std::string scan = "'" + path("scan.ply") + "' --initial '" + path("initial.json") + "' ";
  // No refinement, a one-stage chamfer fit, the scale kept and a 500-vertex working shape.
  writeText("config.json", R"({"refine": false, "fit": {"stages": [{"name": "only", "iterations": 3}]},
                               "preprocess": {"scale_mode": "none", "working_vertices": 500}})");
  const CommandResult result =
      run(registerCommand(scan + "-o '" + path("out") + "' --config '" + path("config.json") + "'"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json report = readJson(path("out/report.json"));
  ASSERT_EQ(report.at("chamfer_fit_stages").size(), 1u);
  EXPECT_EQ(report["chamfer_fit_stages"][0].at("name"), "only");
  EXPECT_LE(report["chamfer_fit_stages"][0].at("iterations").get<int>(), 3);
  EXPECT_FALSE(report.contains("refinement_rounds"));
  EXPECT_THAT(report.at("preprocess").get<std::string>(), HasSubstr("scale 1 (none: kept)"));
  EXPECT_THAT(report.at("preprocess").get<std::string>(), HasSubstr("working 500 vertices"));
  const std::vector<std::pair<std::string, std::string>> refused = {
      {R"({"refine": "no"})", "bad.json: refine: expected true or false, got \"no\""},
      {R"({"full_fits": 1.5})", "bad.json: full_fits: expected an integer, got 1.5"},
      {R"({"fit": {"num_shape": "4"}})", "bad.json: fit: num_shape: expected an integer, got \"4\""},
      {R"({"preprocess": []})", "bad.json: preprocess: expected an object, got []"},
  };
  for (const auto& [config, message] : refused) {
    writeText("bad.json", config);
    const CommandResult bad =
        run(registerCommand(scan + "-o '" + path("bad") + "' --config '" + path("bad.json") + "'"));
    EXPECT_NE(bad.exit_code, 0) << config;
    EXPECT_THAT(bad.output, HasSubstr(message)) << config;
    EXPECT_FALSE(fs::exists(path("bad"))) << config;
  }
}

TEST_F(RegisterCliTest, SubdivideRefinesALoopSubdividedTemplate) {
  // From the initial fit, with one short refinement round (the topology is the point).
  writeInitialFitScenario(path("scan.ply"), path("initial.json"));
  writeText("config.json", R"({"refinement": {"rounds": 1, "iterations_per_round": 1}})");
  const CommandResult result =
      run(registerCommand("'" + path("scan.ply") + "' -o '" + path("out") + "' --initial '" + path("initial.json") +
                          "' --subdivide --no-preview --config '" + path("config.json") + "'"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_FALSE(fs::exists(path("out/preview.png")));
  EXPECT_EQ(readJson(path("out/report.json")).at("preview").at("reason"), "turned off");
  // One Loop step: a vertex per template vertex and per edge (a closed mesh has 3F/2
  // edges), four faces per face; fitted.ply keeps the model's topology.
  const BodyModel& model = defaultModel();
  const TriangleMesh registered = readMesh(path("out/registered.ply"));
  EXPECT_EQ(registered.numFaces(), 4 * model.numFaces());
  EXPECT_EQ(registered.numVertices(), model.numVertices() + 3 * model.numFaces() / 2);
  EXPECT_EQ(readMesh(path("out/fitted.ply")).numVertices(), model.numVertices());
  ASSERT_EQ(readJson(path("out/report.json")).at("refinement_rounds").size(), 1u);
}

TEST_F(RegisterCliTest, InitAlignmentSkipsTheSpectralStagesAndStartsFromTheAlignment) {
  // A 2000-vertex remeshed scan; no start hypotheses, no limb search, no refinement and a
  // three-iteration fit (which start is used is the point, not the result). The spectral
  // default would add the landmarks, spectral and correspondence fit stages and start from
  // "spectral".
  VirtualScanOptions options;
  options.mode = ScanMode::RemeshedSurface;
  options.remesh_vertices = 2000;
  options.noise_mm = 1.0;
  options.seed = 51;
  writeMesh(virtualScanOfBody(defaultModel(), randomPlausibleBody(defaultModel(), 51), options).mesh(),
            path("scan.ply"));
  const std::string config =
      R"({"hypotheses": false, "limb_search": false, "refine": false, "fit": {"stages": [{"name": "only", "iterations": 3}]},
                                  "preprocess": {"working_vertices": 500})";
  // Asked for on the command line, and by the config's key alone.
  for (const std::string& way : std::vector<std::string>{"flag", "config"}) {
    writeText("config.json", way == "flag" ? config + "}" : config + R"(, "initialisation": "alignment"})");
    const std::string output = path("out-" + way);
    const CommandResult result =
        run(registerCommand("'" + path("scan.ply") + "' -o '" + output + "' " +
                            (way == "flag" ? "--init alignment " : "") + "--config '" + path("config.json") + "'"));
    ASSERT_EQ(result.exit_code, 0) << result.output;
    const nlohmann::json report = readJson(output + "/report.json");
    EXPECT_EQ(report.at("chosen_start"), "alignment") << way;
    std::vector<std::string> stages;
    for (const nlohmann::json& stage : report.at("stages")) stages.push_back(stage.at("name").get<std::string>());
    EXPECT_EQ(stages, (std::vector<std::string>{"preprocess", "coverage", "chamfer fit", "self-check"})) << way;
    EXPECT_THAT(report["stages"][2].at("detail").get<std::string>(), HasSubstr("start: alignment"));
    EXPECT_FALSE(report.contains("symmetry")) << way;  // no spectral map was made
    EXPECT_TRUE(report.at("hypotheses").empty()) << way;
  }
}

TEST_F(RegisterCliTest, AShardTakesEveryNthEntryAndWritesItsOwnSummary) {
  // Five unreadable entries (each fails at once, nothing is registered): shard 1/2 takes
  // entries 1 and 3, in a summary of its own.
  for (int i = 0; i < 5; ++i) writeText("scan" + std::to_string(i) + ".xyz", "0 0 not-a-number\n");
  writeText("list.txt", "scan0.xyz\nscan1.xyz\nscan2.xyz\nscan3.xyz\nscan4.xyz\n");
  const CommandResult result =
      run(registerCommand("--manifest '" + path("list.txt") + "' -o '" + path("batch") + "' --shard 1/2"));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("0 registered, 0 resumed (complete before this run), 2 failed"));
  EXPECT_THAT(result.output, HasSubstr("2 of 2 scans failed"));
  EXPECT_FALSE(fs::exists(path("batch/summary.csv")));
  const std::string summary = testing::readFileBytes(path("batch/summary-1-of-2.csv"));
  std::vector<std::string> scans;
  std::istringstream rows(summary);
  std::string row;
  std::getline(rows, row);  // the header
  EXPECT_EQ(row.rfind("index,line,scan,output_dir,status,seconds,message", 0), 0u) << row;
  while (std::getline(rows, row)) {
    for (int i = 0; i < 5; ++i) {
      if (row.find("scan" + std::to_string(i) + ".xyz") != std::string::npos)
        scans.push_back("scan" + std::to_string(i));
    }
    EXPECT_THAT(row, HasSubstr(",failed,"));
  }
  EXPECT_EQ(scans, (std::vector<std::string>{"scan1", "scan3"}));
  const CommandResult bad =
      run(registerCommand("--manifest '" + path("list.txt") + "' -o '" + path("batch") + "' --shard 2/2"));
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.output, HasSubstr("shard '2/2': the shard index must be in 0..1"));
}

TEST_F(RegisterCliTest, TheRegisterScanExampleRegistersItsSimulatedScan) {
  // examples/register_scan --simulate, stage by stage through the library: the scan it
  // documents (randomPlausibleBody seed 3, a remeshed surface of 8000 vertices, 2 mm noise,
  // the scanner's default seed) rebuilt here, and its registered.ply measured against it.
  const CommandResult result = run(std::string("'") + HUMANFIT_TEST_REGISTER_SCAN + "' --simulate '" + path("out") +
                                   "' '" + HUMANFIT_TEST_DEFAULT_MODEL + "'");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  for (const char* name :
       {"registered.ply", "fitted.ply", "params.json", "correspondences.txt", "error.ply", "report.json"}) {
    EXPECT_TRUE(fs::exists(path("out/") + name)) << name;
  }
  VirtualScanOptions options;
  options.mode = ScanMode::RemeshedSurface;
  options.remesh_vertices = 8000;
  options.noise_mm = 2.0;
  const Points truth =
      virtualScanOfBody(defaultModel(), randomPlausibleBody(defaultModel(), 3), options).surface.vertices;
  const TriangleMesh registered = readMesh(path("out/registered.ply"));
  ASSERT_EQ(registered.numVertices(), truth.rows());
  const double error = (registered.vertices - truth).rowwise().norm().mean();
  std::printf("register_scan: registered vertex error %.2f mm\n", 1000 * error);
  // Measured 1.56 mm; 3 mm leaves room for compiler differences (a wrong start is
  // centimetres off).
  EXPECT_LT(error, 0.003);
  EXPECT_EQ(readJson(path("out/report.json")).at("status"), "ok");
}

// A batch defaults to one thread per scan and a scan per core the process may use (its CPU
// affinity: taskset, Slurm); --threads alone divides those cores among them. (A broken
// file: the batch fails it at once.)
TEST_F(RegisterCliTest, BatchDefaultsToAScanPerAvailableCore) {
  writeText("broken.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n");
  writeText("list.txt", "broken.ply\n");
  cpu_set_t affinity;
  ASSERT_EQ(sched_getaffinity(0, sizeof(affinity), &affinity), 0);
  const int cores = CPU_COUNT(&affinity);
  const std::string batch = registerCommand("--manifest '" + path("list.txt") + "' -o '" + path("batch") + "'");
  const CommandResult defaults = run(batch);
  EXPECT_NE(defaults.exit_code, 0);
  EXPECT_THAT(defaults.output, HasSubstr("registering 1 scan, " + std::to_string(cores) +
                                         " at once (--jobs), 1 thread each (--threads)"));
  const CommandResult two_threads = run(batch + " --threads 2");
  EXPECT_THAT(two_threads.output, HasSubstr("registering 1 scan, " + std::to_string(std::max(1, cores / 2)) +
                                            " at once (--jobs), 2 threads each (--threads)"));
  const CommandResult one_core = run("taskset -c 0 " + batch);
  EXPECT_THAT(one_core.output, HasSubstr("registering 1 scan, 1 at once (--jobs), 1 thread each (--threads)"));
  for (const char* option : {"--jobs 0", "--threads 0", "--jobs 2000"}) {
    const CommandResult refused = run(batch + " " + option);
    EXPECT_NE(refused.exit_code, 0) << option;
    EXPECT_THAT(refused.output, HasSubstr("not in range 1 to 1024")) << option;
  }
}

TEST_F(RegisterCliTest, RefusesBadArguments) {
  const CommandResult neither = run(registerCommand("-o '" + path("out") + "'"));
  EXPECT_NE(neither.exit_code, 0);
  EXPECT_THAT(neither.output, HasSubstr("give either a SCAN or --manifest"));
  writeText("scan.xyz", "0 0 0\n1 0 0\n0 1 0\n");
  writeText("list.txt", "scan.xyz\n");
  writeText("landmarks.json", "{}");
  const CommandResult both =
      run(registerCommand("'" + path("scan.xyz") + "' --manifest '" + path("list.txt") + "' -o '" + path("out") + "'"));
  EXPECT_NE(both.exit_code, 0);
  EXPECT_THAT(both.output, HasSubstr("give either a SCAN or --manifest LIST.txt (not both, not neither)"));
  for (const char* option : {"--landmarks", "--initial"}) {
    const CommandResult batch = run(registerCommand("--manifest '" + path("list.txt") + "' -o '" + path("out") + "' " +
                                                    option + " '" + path("landmarks.json") + "'"));
    EXPECT_NE(batch.exit_code, 0) << option;
    EXPECT_THAT(batch.output, HasSubstr("--landmarks and --initial belong to one scan; they cannot be used with "
                                        "--manifest"))
        << option;
  }
  EXPECT_FALSE(fs::exists(path("out")));
  writeText("bad.json", "{\"refinement\": {\"stifness\": 2}}");
  const CommandResult config =
      run(registerCommand("'" + path("scan.xyz") + "' -o '" + path("out") + "' --config '" + path("bad.json") + "'"));
  EXPECT_NE(config.exit_code, 0);
  EXPECT_THAT(config.output, HasSubstr("unknown key 'stifness'"));
  EXPECT_FALSE(fs::exists(path("out")));
  // The start hypotheses' keys; the race they replaced is gone.
  writeText("race.json", "{\"race_alignment\": true}");
  const CommandResult race =
      run(registerCommand("'" + path("scan.xyz") + "' -o '" + path("out") + "' --config '" + path("race.json") + "'"));
  EXPECT_NE(race.exit_code, 0);
  EXPECT_THAT(race.output, HasSubstr("unknown key 'race_alignment'"));
  EXPECT_THAT(race.output, HasSubstr("hypotheses (true/false), full_fits, retry_fits"));
  writeText("fits.json", "{\"full_fits\": 0}");
  const CommandResult fits =
      run(registerCommand("'" + path("scan.xyz") + "' -o '" + path("out") + "' --config '" + path("fits.json") + "'"));
  EXPECT_NE(fits.exit_code, 0);
  EXPECT_THAT(fits.output, HasSubstr("full_fits must be >= 1"));
  const CommandResult init = run(registerCommand("'" + path("scan.xyz") + "' -o '" + path("out") + "' --init random"));
  EXPECT_NE(init.exit_code, 0);
  EXPECT_THAT(init.output, HasSubstr("unknown initialisation 'random'; expected 'spectral' or 'alignment'"));
  EXPECT_FALSE(fs::exists(path("out")));
}

}  // namespace
}  // namespace humanfit
