// End-to-end tests of `humanfit simulate`: the scan, its ground-truth files (parameters
// that reproduce the posed body, one correspondence per point that reproduces the point),
// depth views with outliers and holes, remeshes, and errors that leave no file behind.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/pose_io.h"
#include "humanfit/core/mesh_io.h"
#include "run_command.h"
#include "test_support/default_model_test.h"
#include "test_support/temporary_directory.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

struct Correspondence {
  int face;
  Eigen::Vector3d barycentric;
  int view = -1;
  Eigen::Vector3d sensor = Eigen::Vector3d::Zero();
};

std::string cli() { return std::string("'") + HUMANFIT_TEST_CLI + "' simulate '" + HUMANFIT_TEST_DEFAULT_MODEL + "' "; }

std::vector<Correspondence> readCorrespondences(const std::string& path, bool with_sensor) {
  std::ifstream file(path);
  std::vector<Correspondence> rows;
  std::string line;
  while (std::getline(file, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    Correspondence row;
    fields >> row.face >> row.barycentric[0] >> row.barycentric[1] >> row.barycentric[2];
    if (with_sensor) fields >> row.view >> row.sensor[0] >> row.sensor[1] >> row.sensor[2];
    EXPECT_TRUE(fields && (fields >> std::ws).eof()) << "line '" << line << "'";
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json readJson(const std::string& path) {
  std::ifstream file(path);
  return nlohmann::json::parse(file);
}

// The body the truth file describes, posed again from its shape and pose by joint name.
TriangleMesh bodyFromTruth(const BodyModel& model, const nlohmann::json& truth) {
  BodyParameters parameters = BodyParameters::restPose(model);
  const std::vector<double> shape = truth.at("shape").get<std::vector<double>>();
  parameters.shape = Eigen::Map<const Eigen::VectorXd>(shape.data(), static_cast<Eigen::Index>(shape.size()));
  parameters.pose = parsePoseJson(model, truth.at("pose").dump(), "truth pose");
  return posedMesh(model, parameters);
}

Eigen::Vector3d pointOn(const TriangleMesh& mesh, const Correspondence& row) {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) point += row.barycentric[k] * mesh.vertices.row(mesh.faces(row.face, k)).transpose();
  return point;
}

class SimulateCliTest : public testing::DefaultModelTest {
 protected:
  static void SetUpTestSuite() {
    if (testing::haveDefaultModel()) model_ = new BodyModel(loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL));
  }
  static void TearDownTestSuite() { delete model_; }
  testing::TemporaryDirectory directory_{"humanfit_simulate_cli_test"};
  static BodyModel* model_;
};
BodyModel* SimulateCliTest::model_ = nullptr;

TEST_F(SimulateCliTest, SurfaceScanWithTruthThatReproducesEveryPoint) {
  const std::string scan = directory_.file("scan.ply");
  const CommandResult result = run(cli() + "--random-pose 4 --shape 1,-0.5 --points 3000 --seed 9 -o " + scan);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("simulated surface scan: 3000 points (0 outliers)"));
  EXPECT_EQ(directory_.fileNames(), (std::vector<std::string>{"scan.ply", "scan.truth.json", "scan.truth.txt"}));
  const PointCloud cloud = readPointCloud(scan);
  ASSERT_EQ(cloud.numPoints(), 3000);
  EXPECT_FALSE(cloud.hasNormals());  // real scanners deliver none

  const nlohmann::json truth = readJson(directory_.file("scan.truth.json"));
  EXPECT_EQ(truth.at("seed").get<int>(), 9);
  EXPECT_EQ(truth.at("random_pose_seed").get<int>(), 4);
  EXPECT_EQ(truth.at("options").at("mode").get<std::string>(), "surface");
  EXPECT_EQ(truth.at("shape").at(0).get<double>(), 1.0);
  EXPECT_EQ(truth.at("shape").at(1).get<double>(), -0.5);
  EXPECT_EQ(truth.at("pose").size(), static_cast<size_t>(model_->numJoints()));
  EXPECT_EQ(truth.at("correspondences").get<std::string>(), "scan.truth.txt");
  // The random heading is a rotation about +Y.
  EXPECT_EQ(truth.at("pose").at(model_->joint_names[0]).at(0).get<double>(), 0.0);
  EXPECT_NE(truth.at("pose").at(model_->joint_names[0]).at(1).get<double>(), 0.0);

  const std::vector<Correspondence> rows = readCorrespondences(directory_.file("scan.truth.txt"), false);
  ASSERT_EQ(rows.size(), 3000u);
  const TriangleMesh body = bodyFromTruth(*model_, truth);
  double largest = 0.0;
  for (int i = 0; i < 3000; ++i) {
    ASSERT_GE(rows[i].face, 0);
    largest = std::max(largest, (pointOn(body, rows[i]) - cloud.points.row(i).transpose()).norm());
  }
  EXPECT_LT(largest, 2e-6);  // the PLY holds floats
}

TEST_F(SimulateCliTest, DepthViewsWithOutliersHolesAndNormals) {
  const std::string scan = directory_.file("views.ply");
  const CommandResult result =
      run(cli() + "--views 2 --resolution 160 120 --noise-mm 1 --outliers 0.1 --holes 2 --normals -o " + scan);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("from 2 views"));
  const PointCloud cloud = readPointCloud(scan);
  ASSERT_TRUE(cloud.hasNormals());
  const nlohmann::json truth = readJson(directory_.file("views.truth.json"));
  EXPECT_EQ(truth.at("views").size(), 2u);
  EXPECT_EQ(truth.at("holes").size(), 2u);
  const std::vector<Correspondence> rows = readCorrespondences(directory_.file("views.truth.txt"), true);
  ASSERT_EQ(rows.size(), static_cast<size_t>(cloud.numPoints()));
  int outliers = 0;
  for (const Correspondence& row : rows) {
    outliers += row.face < 0;
    ASSERT_TRUE(row.view == 0 || row.view == 1);
    const std::vector<double> view = truth.at("views").at(row.view).get<std::vector<double>>();
    EXPECT_EQ(row.sensor, Eigen::Vector3d(view[0], view[1], view[2]));
  }
  EXPECT_EQ(outliers, truth.at("scan").at("outliers").get<int>());
  EXPECT_LE(std::abs(outliers - 0.1 * cloud.numPoints()), 1.0);
}

TEST_F(SimulateCliTest, PartialIsOneViewFromTheFrontSeeingOnlyFrontFaces) {
  const std::string scan = directory_.file("front.ply");
  const CommandResult result = run(cli() + "--partial --resolution 160 120 -o " + scan);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const PointCloud cloud = readPointCloud(scan);
  const nlohmann::json truth = readJson(directory_.file("front.truth.json"));
  ASSERT_EQ(truth.at("views").size(), 1u);
  const std::vector<double> view = truth.at("views").at(0).get<std::vector<double>>();
  const Eigen::Vector3d sensor(view[0], view[1], view[2]);
  const TriangleMesh body = bodyFromTruth(*model_, truth);
  // The body faces +Z: the one camera stands in front of it.
  EXPECT_GT(sensor.z(), body.vertices.col(2).maxCoeff());
  const std::vector<Correspondence> rows = readCorrespondences(directory_.file("front.truth.txt"), true);
  ASSERT_EQ(rows.size(), static_cast<size_t>(cloud.numPoints()));
  ASSERT_GT(cloud.numPoints(), 500);  // 906 at 160 x 120 pixels
  int facing_away = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].view, 0);
    ASSERT_GE(rows[i].face, 0);
    // Noise-free: each point is on its face, and that face turns towards the camera.
    const Eigen::Vector3d point = cloud.points.row(static_cast<Eigen::Index>(i)).transpose();
    EXPECT_LT((pointOn(body, rows[i]) - point).norm(), 1e-5) << i;  // float PLY
    const Eigen::Vector3d a = body.vertices.row(body.faces(rows[i].face, 0)).transpose();
    const Eigen::Vector3d b = body.vertices.row(body.faces(rows[i].face, 1)).transpose();
    const Eigen::Vector3d c = body.vertices.row(body.faces(rows[i].face, 2)).transpose();
    facing_away += (b - a).cross(c - a).dot(sensor - point) <= 0.0;
  }
  EXPECT_EQ(facing_away, 0);
}

TEST_F(SimulateCliTest, RemeshWritesAMeshOfAnotherConnectivity) {
  const std::string scan = directory_.file("remeshed.ply");
  const CommandResult result = run(cli() + "--remesh 4000 -o " + scan);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const TriangleMesh mesh = readMesh(scan);
  EXPECT_GE(mesh.numVertices(), 4000);
  EXPECT_LT(mesh.numVertices(), model_->numVertices());
  EXPECT_GT(mesh.numFaces(), 7000);
  EXPECT_EQ(readCorrespondences(directory_.file("remeshed.truth.txt"), false).size(),
            static_cast<size_t>(mesh.numVertices()));
}

TEST_F(SimulateCliTest, BadOptionsFailClearlyAndWriteNothing) {
  const std::string scan = directory_.file("bad.ply");
  CommandResult result = run(cli() + "--noise-mm -1 -o " + scan);
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("noise_mm must be >= 0"));
  result = run(cli() + "--outliers 1.5 -o " + scan);
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("outlier_fraction must be in [0, 1)"));
  result = run(cli() + "--views 2 --points 100 -o " + scan);
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("excludes"));
  directory_.file("pose.json");
  std::ofstream(directory_.file("pose.json")) << "{\"no_such_joint\": [0, 0, 1]}";
  result = run(cli() + "--pose " + directory_.file("pose.json") + " -o " + scan);
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("no_such_joint"));
  EXPECT_EQ(directory_.fileNames(), std::vector<std::string>{"pose.json"});
}

}  // namespace
}  // namespace humanfit
