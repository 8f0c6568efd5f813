// End-to-end tests of `humanfit spectrum` and `humanfit match`: the written eigenpairs
// (text and .npz), the written map and coloured PLY, and the errors for bad inputs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/core/mesh_io.h"
#include "humanfit/core/npz.h"
#include "run_command.h"

namespace humanfit {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Unit sphere: an octahedron subdivided `levels` times and projected.
TriangleMesh unitSphere(int levels) {
  std::vector<Eigen::Vector3d> v = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  std::vector<Eigen::Vector3i> f = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> middle;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      if (!middle.count(key)) {
        v.push_back((v[a] + v[b]).normalized());
        middle[key] = static_cast<int>(v.size()) - 1;
      }
      return middle[key];
    };
    std::vector<Eigen::Vector3i> finer;
    for (const auto& t : f) {
      const int ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
      finer.insert(finer.end(), {{t[0], ab, ca}, {t[1], bc, ab}, {t[2], ca, bc}, {ab, bc, ca}});
    }
    f = finer;
  }
  TriangleMesh mesh;
  mesh.vertices.resize(static_cast<int>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) mesh.vertices.row(i) = v[i].transpose();
  mesh.faces.resize(static_cast<int>(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i) mesh.faces.row(i) = f[i].transpose();
  return mesh;
}

class SpectralCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = fs::temp_directory_path() /
                 ("humanfit_spectral_cli_test_" + std::to_string(::getpid()) + "_" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }
  std::string path(const std::string& name) const { return (directory_ / name).string(); }
  static std::string cli() { return std::string("'") + HUMANFIT_TEST_CLI + "' "; }
  fs::path directory_;
};

TEST_F(SpectralCliTest, SpectrumTextAndNpzMatchTheSphere) {
  writeMesh(unitSphere(4), path("sphere.ply"), {PlyEncoding::BinaryLittleEndian, PlyValueType::Float64});
  CommandResult result = run(cli() + "spectrum " + path("sphere.ply") + " -k 9 -o " + path("spectrum.txt") +
                             " --ply " + path("colored.ply") + " --color-function 1");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("9 eigenpairs"));
  std::ifstream in(path("spectrum.txt"));
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "# humanfit spectrum 1026 9");
  std::vector<double> values(9);
  for (double& value : values) in >> value;
  EXPECT_NEAR(values[0], 0.0, 1e-8);
  for (int i = 1; i < 4; ++i) EXPECT_NEAR(values[i], 2.0, 0.04) << i;
  for (int i = 4; i < 9; ++i) EXPECT_NEAR(values[i], 6.0, 0.12) << i;
  int rows = 0;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    double entry;
    int count = 0;
    while (fields >> entry) ++count;
    EXPECT_EQ(count, 9);
    ++rows;
  }
  EXPECT_EQ(rows, 1026);
  const TriangleMesh colored = readMesh(path("colored.ply"));
  EXPECT_TRUE(colored.hasColors());

  result = run(cli() + "spectrum " + path("sphere.ply") + " -k 9 -o " + path("spectrum.npz"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const auto arrays = readNpz(path("spectrum.npz"));
  ASSERT_EQ(arrays.count("eigenvalues"), 1u);
  EXPECT_EQ(arrays.at("eigenvectors").shape, (std::vector<std::size_t>{1026, 9}));
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(arrays.at("eigenvalues").numbers[i], values[i], 1e-12 * (1 + values[i]));
}

TEST_F(SpectralCliTest, SpectrumErrors) {
  std::ofstream(path("cloud.xyz")) << "0 0 0\n1 0 0\n0 1 0\n";
  CommandResult result = run(cli() + "spectrum " + path("cloud.xyz") + " -o " + path("out.txt"));
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.output, HasSubstr("has no faces; point-cloud spectra are not implemented yet"));
  writeMesh(unitSphere(1), path("small.ply"));
  result = run(cli() + "spectrum " + path("small.ply") + " -k 40 -o " + path("out.txt"));
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.output, HasSubstr("asked for 40 eigenpairs of a 18-vertex shape"));
  EXPECT_FALSE(fs::exists(path("out.txt")));
}

TEST_F(SpectralCliTest, MatchTemplateToPosedBody) {
  const BodyModel model = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  BodyParameters parameters = BodyParameters::restPose(model);
  parameters.pose.segment<3>(3 * model.jointIndex("lowerarm_l")) = Eigen::Vector3d(0, 0, 0.7);
  parameters.pose.segment<3>(3 * model.jointIndex("thigh_r")) = Eigen::Vector3d(-0.4, 0, 0);
  writeMesh(templateMesh(model), path("template.ply"), {PlyEncoding::BinaryLittleEndian, PlyValueType::Float64});
  writeMesh(posedMesh(model, parameters), path("posed.ply"), {PlyEncoding::BinaryLittleEndian, PlyValueType::Float64});
  // Landmarks: head top and the extreme vertices left, right, front and back.
  const Points& v = model.template_vertices;
  Eigen::Index top, left, right, front, back;
  v.col(1).maxCoeff(&top);
  v.col(0).maxCoeff(&left);
  v.col(0).minCoeff(&right);
  v.col(2).maxCoeff(&front);
  v.col(2).minCoeff(&back);
  std::ofstream landmarks(path("landmarks.txt"));
  landmarks << "# source target\n";
  for (Eigen::Index l : {top, left, right, front, back}) landmarks << l << " " << l << "\n";
  landmarks.close();
  const CommandResult result = run(cli() + "match " + path("template.ply") + " " + path("posed.ply") + " -o " +
                                   path("map.txt") + " --landmarks " + path("landmarks.txt") +
                                   " --k 40 --zoomout 20:40 --step 10");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("ZoomOut to 40 x 40"));
  std::ifstream in(path("map.txt"));
  std::vector<int> map;
  for (int j; in >> j;) map.push_back(j);
  ASSERT_EQ(static_cast<int>(map.size()), model.numVertices());
  // The map is the identity up to small slips: mean rest-pose distance under 4 cm.
  double total = 0;
  for (int i = 0; i < model.numVertices(); ++i) {
    ASSERT_GE(map[i], 0);
    ASSERT_LT(map[i], model.numVertices());
    total += (v.row(i) - v.row(map[i])).norm();
  }
  EXPECT_LT(total / model.numVertices(), 0.04);
  const TriangleMesh colored = readMesh(path("map.ply"));
  EXPECT_EQ(colored.numVertices(), model.numVertices());
  EXPECT_TRUE(colored.hasColors());
}

TEST_F(SpectralCliTest, MatchRejectsBadLandmarksAndZoomOut) {
  writeMesh(unitSphere(2), path("a.ply"));
  std::ofstream(path("bad.txt")) << "1 2\n3 x\n";
  CommandResult result = run(cli() + "match " + path("a.ply") + " " + path("a.ply") + " -o " + path("map.txt") +
                             " --landmarks " + path("bad.txt"));
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.output, HasSubstr("bad.txt: line 2: expected 'SOURCE_VERTEX TARGET_VERTEX', found '3 x'"));
  result = run(cli() + "match " + path("a.ply") + " " + path("a.ply") + " -o " + path("map.txt") + " --zoomout 30:20");
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.output, HasSubstr("--zoomout must be K0:K1"));
  EXPECT_FALSE(fs::exists(path("map.txt")));
}

}  // namespace
}  // namespace humanfit
