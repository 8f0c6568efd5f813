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
#include "humanfit/spectral/cotangent_laplacian.h"
#include "humanfit/spectral/eigenpairs.h"
#include "cli_test_fixture.h"
#include "spectral/test_meshes.h"
#include "run_command.h"
#include "test_support/default_model_test.h"

namespace humanfit {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class SpectralCliTest : public CliTestFixture {
 protected:
  static std::string cli() { return std::string("'") + HUMANFIT_TEST_CLI + "' "; }
};

TEST_F(SpectralCliTest, SpectrumTextAndNpzMatchTheSphere) {
  writeMesh(test::icosphere(4), path("sphere.ply"), {PlyEncoding::BinaryLittleEndian, PlyValueType::Float64});
  CommandResult result = run(cli() + "spectrum " + path("sphere.ply") + " -k 9 -o " + path("spectrum.txt") + " --ply " +
                             path("colored.ply") + " --color-function 1");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("9 eigenpairs"));
  std::ifstream in(path("spectrum.txt"));
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "# humanfit spectrum 2562 9");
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
  EXPECT_EQ(rows, 2562);
  const TriangleMesh colored = readMesh(path("colored.ply"));
  EXPECT_TRUE(colored.hasColors());

  result = run(cli() + "spectrum " + path("sphere.ply") + " -k 9 -o " + path("spectrum.npz"));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const auto arrays = readNpz(path("spectrum.npz"));
  ASSERT_EQ(arrays.count("eigenvalues"), 1u);
  EXPECT_EQ(arrays.at("eigenvectors").shape, (std::vector<std::size_t>{2562, 9}));
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(arrays.at("eigenvalues").numbers[i], values[i], 1e-12 * (1 + values[i]));
}

TEST_F(SpectralCliTest, SpectrumMassOptionPicksTheMassMatrix) {
  // A coarse sphere (162 vertices), where the three mass matrices give visibly different
  // spectra: each run's eigenvalues are the library's with that mass matrix.
  const TriangleMesh sphere = test::icosphere(2);
  writeMesh(sphere, path("sphere.ply"), {PlyEncoding::BinaryLittleEndian, PlyValueType::Float64});
  const SparseMatrix laplacian = cotangentLaplacian(sphere);
  EigenpairOptions options;
  options.count = 6;
  std::vector<double> fourth;  // eigenvalue 4 (the first of the l = 2 band) of each run
  for (const auto& [name, type] : std::vector<std::pair<std::string, MassType>>{
           {"voronoi", MassType::Voronoi}, {"barycentric", MassType::Barycentric}, {"full", MassType::Full}}) {
    SCOPED_TRACE(name);
    const CommandResult result =
        run(cli() + "spectrum " + path("sphere.ply") + " -k 6 --mass " + name + " -o " + path(name + ".npz"));
    ASSERT_EQ(result.exit_code, 0) << result.output;
    const std::vector<double> values = readNpz(path(name + ".npz")).at("eigenvalues").numbers;
    const Eigenbasis expected = laplacianEigenpairs(laplacian, massMatrix(sphere, type), options);
    ASSERT_EQ(values.size(), 6u);
    for (int i = 1; i < 6; ++i) EXPECT_NEAR(values[i], expected.eigenvalues[i], 1e-8 * expected.eigenvalues[i]) << i;
    fourth.push_back(values[4]);
  }
  // The consistent (full) mass raises the eigenvalues over the lumped ones.
  EXPECT_GT(fourth[2], fourth[0] * 1.005);
  EXPECT_GT(fourth[2], fourth[1] * 1.005);
  const CommandResult bad = run(cli() + "spectrum " + path("sphere.ply") + " -k 6 --mass lumped -o " + path("x.npz"));
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.output, HasSubstr("--mass must be voronoi, barycentric or full, not 'lumped'"));
  EXPECT_FALSE(fs::exists(path("x.npz")));
}

TEST_F(SpectralCliTest, SpectrumErrors) {
  std::ofstream(path("cloud.xyz")) << "0 0 0\n1 0 0\n0 1 0\n";
  CommandResult result = run(cli() + "spectrum " + path("cloud.xyz") + " -o " + path("out.txt"));
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.output, HasSubstr("has no faces; point-cloud spectra are not implemented yet"));
  writeMesh(test::icosphere(0), path("small.ply"));
  result = run(cli() + "spectrum " + path("small.ply") + " -k 40 -o " + path("out.txt"));
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.output, HasSubstr("asked for 40 eigenpairs of a 12-vertex shape"));
  EXPECT_FALSE(fs::exists(path("out.txt")));
}

TEST_F(SpectralCliTest, MatchTemplateToPosedBody) {
  HUMANFIT_SKIP_WITHOUT_DEFAULT_MODEL();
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
  const CommandResult result =
      run(cli() + "match " + path("template.ply") + " " + path("posed.ply") + " -o " + path("map.txt") +
          " --landmarks " + path("landmarks.txt") + " --k 40 --zoomout 20:40 --step 10");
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
  writeMesh(test::icosphere(2), path("a.ply"));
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
