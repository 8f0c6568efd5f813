// End-to-end tests of `humanfit normals`: the written normals, their orientation, the
// confidence scalar, and the errors for bad inputs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "fitting/synthetic_surfaces.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/core/mesh_io.h"
#include "cli_test_fixture.h"
#include "run_command.h"
#include "test_support/default_model_test.h"

namespace humanfit {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class NormalsCliTest : public CliTestFixture {
 protected:
  void SetUp() override {
    sphere_ = testing::sampleSphere(3000, Eigen::Vector3d(0.5, 1.0, -2.0));
    testing::addNoise(sphere_, 0.001);
    PointCloud cloud;
    cloud.points = sphere_.points;
    writePointCloud(cloud, path("sphere.xyz"));
  }
  static std::string cli() { return std::string("'") + HUMANFIT_TEST_CLI + "' normals "; }
  // Fraction of the written normals within 3 degrees of the true outward normal.
  double fractionOutward(const PointCloud& written) const {
    const Eigen::VectorXd cosines = written.normals.cwiseProduct(sphere_.true_normals).rowwise().sum();
    return (cosines.array() > std::cos(3.0 * M_PI / 180.0)).cast<double>().mean();
  }
  testing::SyntheticScan sphere_;
};

TEST_F(NormalsCliTest, WritesOutwardNormalsWithConfidence) {
  const CommandResult result = run(cli() + path("sphere.xyz") + " -o " + path("out.ply") + " --k 16");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("robust normals: 3000 points"));
  EXPECT_THAT(result.output, HasSubstr("wrote "));
  const PointCloud written = readPointCloud(path("out.ply"));
  ASSERT_EQ(written.numPoints(), 3000);
  ASSERT_TRUE(written.hasNormals());
  EXPECT_EQ(fractionOutward(written), 1.0);
  ASSERT_EQ(written.scalars.count("confidence"), 1u);
  ASSERT_EQ(written.scalars.count("inlier"), 1u);
  EXPECT_GT(written.scalars.at("confidence").minCoeff(), 0.8);
  EXPECT_LE(written.scalars.at("confidence").maxCoeff(), 1.0);
  // Float PLY: the points are written back unchanged (to float precision).
  EXPECT_LT((written.points - sphere_.points).cwiseAbs().maxCoeff(), 1e-6);
}

TEST_F(NormalsCliTest, ViewpointPcaRadiusAndDenoise) {
  // A viewpoint at the centre turns every normal inward.
  CommandResult result = run(cli() + path("sphere.xyz") + " -o " + path("in.ply") +
                             " --method pca --radius 0.15 --orient viewpoint 0.5,1,-2");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  PointCloud written = readPointCloud(path("in.ply"));
  EXPECT_EQ(fractionOutward(PointCloud{written.points, -written.normals, {}, {}}), 1.0);
  result = run(cli() + path("sphere.xyz") + " -o " + path("denoised.ply") + " --loss tukey --denoise");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  written = readPointCloud(path("denoised.ply"));
  const Eigen::RowVector3d centre(0.5, 1.0, -2.0);
  const double before = ((sphere_.points.rowwise() - centre).rowwise().norm().array() - 1.0).abs().mean();
  const double after = ((written.points.rowwise() - centre).rowwise().norm().array() - 1.0).abs().mean();
  EXPECT_LT(after, 0.7 * before);
}

TEST_F(NormalsCliTest, KeepUsesTheInputNormalsSigns) {
  PointCloud inward;
  inward.points = sphere_.points;
  inward.normals = -sphere_.true_normals;
  writePointCloud(inward, path("inward.ply"));
  CommandResult result = run(cli() + path("inward.ply") + " -o " + path("kept.ply") + " --orient keep --method pca");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const PointCloud written = readPointCloud(path("kept.ply"));
  EXPECT_EQ(fractionOutward(PointCloud{written.points, -written.normals, {}, {}}), 1.0);
  result = run(cli() + path("sphere.xyz") + " -o " + path("kept2.ply") + " --orient keep");
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("the input has no normals"));
}

// --consensus-passes on a sphere with 0.5% noise, 20% near-surface and 10% scattered
// outliers (k = 30): the clean points' normals come out closer to the truth than plain
// IRLS's (library measurement on this kind of data: 0.46 vs 0.61 of PCA's error).
TEST_F(NormalsCliTest, ConsensusPassesImproveNormalsAmongNearSurfaceOutliers) {
  testing::SyntheticScan scan = testing::sampleSphere(4000);
  testing::addNoise(scan, 0.005);
  testing::addNearSurfaceOutliers(scan, 0.2);
  testing::addScatteredOutliers(scan, 0.1);
  PointCloud cloud;
  cloud.points = scan.points;
  writePointCloud(cloud, path("outliers.xyz"));
  const auto meanCleanErrorDegrees = [&](const std::string& extra) {
    const CommandResult result = run(cli() + path("outliers.xyz") + " -o " + path("n.ply") + " --k 30" + extra);
    EXPECT_EQ(result.exit_code, 0) << result.output;
    const PointCloud written = readPointCloud(path("n.ply"));
    double sum = 0;
    int count = 0;
    for (Eigen::Index i = 0; i < written.normals.rows(); ++i) {
      if (!scan.clean[i]) continue;
      const double cosine = std::min(1.0, std::abs(written.normals.row(i).dot(scan.true_normals.row(i))));
      sum += std::acos(cosine) * 180.0 / M_PI;
      ++count;
    }
    return sum / count;
  };
  const double plain = meanCleanErrorDegrees("");
  const double consensus = meanCleanErrorDegrees(" --consensus-passes 2");
  std::cout << "clean points' mean normal error: plain " << plain << " deg, 2 consensus passes " << consensus
            << " deg\n";
  EXPECT_LT(consensus, 0.85 * plain);
  const CommandResult refused = run(cli() + path("outliers.xyz") + " -o " + path("x.ply") + " --consensus-passes 11");
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_THAT(refused.output, HasSubstr("--consensus-passes"));
  EXPECT_FALSE(fs::exists(path("x.ply")));
}

// A mesh input is oriented over its own edges: on the default body, whose lips and toes
// touch, the nearest-neighbour graph leaves 232 of the well-estimated normals inward
// (normal_orientation_test), the mesh's edges none.
TEST_F(NormalsCliTest, MeshInputIsOrientedOverItsEdges) {
  HUMANFIT_SKIP_WITHOUT_DEFAULT_MODEL();
  const BodyModel model = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  const TriangleMesh body = posedMesh(model, BodyParameters::restPose(model));
  writeMesh(body, path("body.ply"));
  const CommandResult result =
      run(cli() + path("body.ply") + " -o " + path("body_normals.ply") + " --method pca --k 16");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("(over the mesh's edges)"));
  const PointCloud written = readPointCloud(path("body_normals.ply"));
  ASSERT_EQ(written.numPoints(), body.numVertices());
  const Points truth = testing::referenceVertexNormals(body);
  int good = 0, inward = 0;
  for (int i = 0; i < body.numVertices(); ++i) {
    const double cosine = written.normals.row(i).dot(truth.row(i));
    if (std::abs(cosine) < 0.5) continue;
    ++good;
    inward += cosine < 0.0;
  }
  EXPECT_GT(good, 0.95 * body.numVertices());
  EXPECT_EQ(inward, 0);
}

TEST_F(NormalsCliTest, BadInputsFailWithClearMessagesAndWriteNothing) {
  writeText("few.xyz", "0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n");
  CommandResult result = run(cli() + path("few.xyz") + " -o " + path("out.ply"));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("5 points, fewer than k = 20"));
  writeText("nan.xyz", "0 0 0\nnan nan nan\n");
  result = run(cli() + path("nan.xyz") + " -o " + path("out.ply"));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("nan.xyz"));
  writeText("empty.xyz", "# nothing\n");
  result = run(cli() + path("empty.xyz") + " -o " + path("out.ply"));
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("empty.xyz"));
  result = run(cli() + path("sphere.xyz") + " -o " + path("out.ply") + " --loss bisquare");
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("unknown robust loss 'bisquare'; valid names: least-squares"));
  result = run(cli() + path("sphere.xyz") + " -o " + path("out.ply") + " --orient viewpoint 1,2");
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("expected X,Y,Z"));
  result = run(cli() + path("sphere.xyz") + " -o " + path("out.ply") + " --method svd");
  EXPECT_NE(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("valid names: pca, robust, lms"));
  EXPECT_FALSE(fs::exists(path("out.ply")));
}

}  // namespace
}  // namespace humanfit
