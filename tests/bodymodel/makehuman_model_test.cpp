// Tests of the MakeHuman converter (buildMakeHumanModel) on the real CC0 assets.
//
// The model-level tests check the default model the build wrote with the default options
// (apps/build_default_model.cpp: 1500 training and 200 held-out bodies, 20 components) and
// the report written beside it, so what is asserted is the model users get; the asset
// readers and the sampler are tested directly.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../../bodymodel/src/makehuman_assets.h"
#include "../../bodymodel/src/makehuman_population.h"
#include "../../bodymodel/src/makehuman_skeleton.h"
#include "../../bodymodel/src/makehuman_targets.h"
#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/makehuman_model.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/core/error.h"
#include "test_support/default_model_test.h"
#include "test_support/temporary_directory.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

const std::string kAssets = HUMANFIT_TEST_ASSETS;

// The model under test is the default model exactly as the build wrote it (default
// options: 1500 training and 200 held-out bodies, 20 components), with its report.
class MakeHumanModelTest : public testing::DefaultModelTest {
 protected:
  static void SetUpTestSuite() {
    if (!testing::haveDefaultModel()) return;
    built_ = std::make_unique<MakeHumanModel>();
    built_->model = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
    built_->report =
        readMakeHumanReport(std::string(HUMANFIT_TEST_BINARY_DIR) + "/models/humanfit-default.report.json");
  }
  static void TearDownTestSuite() { built_.reset(); }
  static const BodyModel& model() { return built_->model; }
  static const MakeHumanModelReport& report() { return built_->report; }

 private:
  static std::unique_ptr<MakeHumanModel> built_;
};

std::unique_ptr<MakeHumanModel> MakeHumanModelTest::built_;

TEST_F(MakeHumanModelTest, SkeletonIsTheGameEngineRigWithoutRoot) {
  const BodyModel& body = model();
  ASSERT_EQ(body.numJoints(), 52);
  EXPECT_EQ(body.joint_names[0], "pelvis");
  EXPECT_EQ(body.parents[0], -1);
  for (int k = 1; k < body.numJoints(); ++k) EXPECT_LT(body.parents[k], k) << body.joint_names[k];
  EXPECT_EQ(std::count(body.joint_names.begin(), body.joint_names.end(), "Root"), 0);
  const auto parentName = [&](const std::string& joint) {
    return body.joint_names[body.parents[body.jointIndex(joint)]];
  };
  EXPECT_EQ(parentName("calf_l"), "thigh_l");
  EXPECT_EQ(parentName("thigh_r"), "pelvis");
  EXPECT_EQ(parentName("spine_01"), "pelvis");
  EXPECT_EQ(parentName("hand_l"), "lowerarm_l");
  EXPECT_EQ(parentName("index_02_r"), "index_01_r");
  EXPECT_EQ(parentName("head"), "neck_01");
  EXPECT_NO_THROW(validateBodyModel(body, "MakeHuman model"));
}

TEST_F(MakeHumanModelTest, TemplateIsTheBodySurfaceInMetres) {
  const BodyModel& body = model();
  ASSERT_EQ(body.numVertices(), 13380);
  ASSERT_EQ(body.numFaces(), 26756);
  EXPECT_EQ(body.faces.minCoeff(), 0);
  EXPECT_EQ(body.faces.maxCoeff(), 13379);
  // A-pose mean body: its extent in Y is its height.
  const double height = body.template_vertices.col(1).maxCoeff() - body.template_vertices.col(1).minCoeff();
  EXPECT_GT(height, 1.5);
  EXPECT_LT(height, 1.9);
  // Facing +Z: on each foot's sole (its vertices within 3 cm of the floor) the toes reach
  // further in front of the ankle joint than the heel reaches behind it (measured 188 and
  // 50 mm; a model facing -Z has them the other way round).
  const Points rest_joints = body.joint_regressor * body.template_vertices;  // J = R V
  const double floor = body.template_vertices.col(1).minCoeff();
  for (const char* ankle_name : {"foot_l", "foot_r"}) {
    const Eigen::RowVector3d ankle = rest_joints.row(body.jointIndex(ankle_name));
    double toe = -1e9, heel = 1e9;
    int sole = 0;
    for (int v = 0; v < body.numVertices(); ++v) {
      const Eigen::RowVector3d p = body.template_vertices.row(v);
      if (p.y() > floor + 0.03 || (p.x() > 0) != (ankle.x() > 0)) continue;
      toe = std::max(toe, p.z());
      heel = std::min(heel, p.z());
      ++sole;
    }
    std::printf("%s: %d sole vertices, toes %.1f mm in front of the ankle, heel %.1f mm behind\n", ankle_name, sole,
                1000 * (toe - ankle.z()), 1000 * (ankle.z() - heel));
    ASSERT_GT(sole, 20) << ankle_name;
    EXPECT_GT(toe - ankle.z(), 2.0 * (ankle.z() - heel)) << ankle_name;
    EXPECT_GT(ankle.z() - heel, 0.0) << ankle_name;
  }
  EXPECT_FALSE(body.hasPoseBlendShapes());
  EXPECT_EQ(body.pose_directions.rows(), 3 * 13380);
}

TEST_F(MakeHumanModelTest, ShapeSpaceIsOrthogonalAndScaledByStandardDeviations) {
  const BodyModel& body = model();
  ASSERT_EQ(body.numShapeComponents(), 20);
  ASSERT_EQ(body.shape_directions.rows(), 3 * 13380);
  const Eigen::VectorXd& deviations = report().component_standard_deviations;
  const Eigen::VectorXd& explained = report().explained_variance;
  ASSERT_EQ(deviations.size(), 20);
  ASSERT_EQ(explained.size(), 20);
  for (int k = 0; k < 20; ++k) {
    EXPECT_NEAR(body.shape_directions.col(k).norm(), deviations(k), 1e-9 * deviations(k));
    EXPECT_DOUBLE_EQ(body.shape_standard_deviations(k), deviations(k));
    EXPECT_DOUBLE_EQ(body.shape_explained_variance(k), explained(k));
    EXPECT_GT(explained(k), 0.0);
    EXPECT_LT(explained(k), 1.0);
    if (k > 0) {
      EXPECT_LE(deviations(k), deviations(k - 1));
      EXPECT_LE(explained(k), explained(k - 1));
    }
    for (int j = 0; j < k; ++j) {
      const double cosine = body.shape_directions.col(k).dot(body.shape_directions.col(j)) /
                            (body.shape_directions.col(k).norm() * body.shape_directions.col(j).norm());
      EXPECT_LT(std::abs(cosine), 1e-8) << "components " << j << " and " << k;
    }
  }
  EXPECT_LE(explained.sum(), 1.0 + 1e-12);
}

// A body sampled from MakeHuman's targets with a seed that the population did not use is
// reproduced by the projection onto the first 16 components. Measured on 50 such bodies:
// 3.1 mm mean vertex error (worst body 4.4 mm) with a 400-body PCA, 3.0 mm
// (worst 4.6 mm) with the default 1500 bodies (2.4 mm with all 20 components).
// Bound: 4 mm mean over these 10 bodies.
TEST_F(MakeHumanModelTest, UnseenBodiesAreReproducedByTheFirstSixteenComponents) {
  using namespace makehuman;
  MakeHumanShapeAssets assets = readShapeAssets(kAssets);
  const std::vector<BodyParameters> bodies =
      sampleBodyParameters(10, 987654, false, static_cast<int>(assets.modifiers.size()));
  const Population unseen = composeBodies(bodies, assets, {});
  const BodyModel& body = model();
  const Eigen::Map<const Eigen::VectorXd> mean(body.template_vertices.data(), 3 * body.numVertices());
  const Eigen::MatrixXd basis = body.shape_directions.leftCols(16);
  double mean_error = 0;
  for (int s = 0; s < unseen.body_vertices.rows(); ++s) {
    const Eigen::VectorXd offset = unseen.body_vertices.row(s).transpose().cast<double>() - mean;
    // Orthogonal columns: the least-squares coefficients are S^T d / |S_k|^2.
    const Eigen::VectorXd betas = (basis.transpose() * offset).cwiseQuotient(basis.colwise().squaredNorm().transpose());
    const Eigen::VectorXd residual = offset - basis * betas;
    double error = 0;
    for (int i = 0; i < body.numVertices(); ++i) error += residual.segment<3>(3 * i).norm();
    mean_error += error / body.numVertices() / unseen.body_vertices.rows();
  }
  EXPECT_LT(mean_error, 0.004);
  EXPECT_GT(mean_error, 0.0);
}

TEST_F(MakeHumanModelTest, JointRegressorIsSparseConvexAndAccurate) {
  const SparseMatrixRowMajor& regressor = model().joint_regressor;
  ASSERT_EQ(regressor.rows(), 52);
  ASSERT_EQ(regressor.cols(), 13380);
  for (int joint = 0; joint < regressor.rows(); ++joint) {
    double sum = 0;
    int non_zeros = 0;
    for (SparseMatrixRowMajor::InnerIterator it(regressor, joint); it; ++it) {
      EXPECT_GE(it.value(), 1e-4) << model().joint_names[joint];
      sum += it.value();
      ++non_zeros;
    }
    EXPECT_NEAR(sum, 1.0, 1e-9) << model().joint_names[joint];
    EXPECT_GT(non_zeros, 0);
    EXPECT_LT(non_zeros, 300) << model().joint_names[joint];
  }
  ASSERT_EQ(report().joint_errors.size(), 52u);
  EXPECT_LT(report().mean_joint_error, 0.005);
  for (int joint = 0; joint < 52; ++joint) {
    const JointRegressorError& error = report().joint_errors[joint];
    EXPECT_EQ(error.joint_name, model().joint_names[joint]);
    EXPECT_LE(error.mean_error, error.max_error);
    EXPECT_LE(error.max_error, report().max_joint_error);
    EXPECT_THAT(error.target_definition, ::testing::AnyOf("joint cube", "skin ring"));
  }
  // The knee cubes wander relative to the knee's skin (> 1 cm): redefined as skin rings;
  // the wrists follow the skin to well under a millimetre.
  EXPECT_EQ(report().joint_errors[model().jointIndex("calf_l")].target_definition, "skin ring");
  EXPECT_EQ(report().joint_errors[model().jointIndex("hand_l")].target_definition, "joint cube");
  EXPECT_LT(report().joint_errors[model().jointIndex("hand_l")].mean_error, 0.001);
}

TEST_F(MakeHumanModelTest, SkinningWeightsAndMirrorAreComplete) {
  const BodyModel& body = model();
  ASSERT_EQ(body.skinning_weights.rows(), 13380);
  ASSERT_EQ(body.skinning_weights.cols(), 52);
  for (int vertex = 0; vertex < body.numVertices(); ++vertex) {
    double sum = 0;
    for (SparseMatrixRowMajor::InnerIterator it(body.skinning_weights, vertex); it; ++it) {
      ASSERT_GT(it.value(), 0.0);
      sum += it.value();
    }
    ASSERT_NEAR(sum, 1.0, 1e-9) << "vertex " << vertex;
  }
  ASSERT_EQ(body.mirror.size(), 13380u);
  double worst_asymmetry = 0;
  for (int vertex = 0; vertex < body.numVertices(); ++vertex) {
    const int image = body.mirror[vertex];
    ASSERT_GE(image, 0);
    ASSERT_LT(image, 13380);
    ASSERT_EQ(body.mirror[image], vertex) << "vertex " << vertex;
    const Eigen::RowVector3d reflected(-body.template_vertices(image, 0), body.template_vertices(image, 1),
                                       body.template_vertices(image, 2));
    worst_asymmetry = std::max(worst_asymmetry, (body.template_vertices.row(vertex) - reflected).norm());
  }
  // The population is symmetric (sided local targets get one value for both sides); the
  // assets' own left/right asymmetry leaves 1.6 mm at worst.
  EXPECT_LT(worst_asymmetry, 3e-3);
}

TEST_F(MakeHumanModelTest, ReportIsWrittenAsJson) {
  const testing::TemporaryDirectory folder("humanfit_makehuman_report_test");
  const std::string path = folder.file("report.json");
  writeMakeHumanReport(report(), path);
  std::ifstream stream(path);
  const nlohmann::json json = nlohmann::json::parse(stream);
  EXPECT_EQ(json.at("population_size").get<int>(), MakeHumanModelOptions().population_size);
  EXPECT_EQ(json.at("held_out_size").get<int>(), MakeHumanModelOptions().held_out_size);
  EXPECT_EQ(json.at("explained_variance").size(), 20u);
  EXPECT_DOUBLE_EQ(json.at("explained_variance")[0].get<double>(), report().explained_variance(0));
  ASSERT_EQ(json.at("joint_errors").size(), 52u);
  EXPECT_EQ(json.at("joint_errors")[0].at("joint").get<std::string>(), "pelvis");
  EXPECT_DOUBLE_EQ(json.at("mean_joint_error_metres").get<double>(), report().mean_joint_error);
  EXPECT_EQ(folder.fileNames(), std::vector<std::string>{"report.json"});  // no temporary left behind
  EXPECT_THAT(report().summary(), HasSubstr("calf_l"));
  const MakeHumanModelReport read_back = readMakeHumanReport(path);
  EXPECT_EQ(read_back.explained_variance, report().explained_variance);
  EXPECT_EQ(read_back.component_standard_deviations, report().component_standard_deviations);
  ASSERT_EQ(read_back.joint_errors.size(), report().joint_errors.size());
  EXPECT_EQ(read_back.joint_errors[17].max_error, report().joint_errors[17].max_error);
  EXPECT_EQ(read_back.joint_errors[17].target_definition, report().joint_errors[17].target_definition);
  std::ofstream(folder.file("broken.json")) << R"({"population_size": 10})";
  try {
    readMakeHumanReport(folder.file("broken.json"));
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), HasSubstr("broken.json"));
    EXPECT_THAT(error.what(), HasSubstr("held_out_size"));
  }
}

// Without building the model: the asset readers and the sampler.

TEST(MakeHumanAssets, RigDefaultPositionsMatchTheDefaultBody) {
  // MakeHuman's default human (every macro at 0.5, race 1/3 each) through our multilinear
  // blend gives the rig's default_position of every joint after (x, y, z)_blender =
  // (x, -z, y)_obj * 0.1: checks the blend, the cube means and the frame change at once.
  using namespace makehuman;
  MakeHumanShapeAssets assets = readShapeAssets(kAssets);
  const int num_vertices = static_cast<int>(assets.base_mesh.vertices.rows());
  const VertexGroups groups = readVertexGroups(kAssets + "/mesh_metadata/basemesh_vertex_groups.json");
  const std::vector<RigBone> bones = readRig(kAssets + "/rigs/standard/rig.game_engine.json", groups, num_vertices);
  const std::string weights_path = kAssets + "/rigs/standard/weights.game_engine.json";
  const Skeleton skeleton =
      buildSkeleton(bones, readSkinningWeights(weights_path, num_vertices), kBodyVertexCount, weights_path);
  const Population body = composeBodies({BodyParameters{}}, assets, skeleton.head_vertices);
  for (std::size_t joint = 0; joint < skeleton.joint_names.size(); ++joint) {
    const Eigen::Vector3d position = body.point_positions.row(0).segment<3>(3 * joint).transpose();
    EXPECT_LT((position - skeleton.default_positions[joint]).norm(), 1e-5) << skeleton.joint_names[joint];
  }
  // The base mesh alone is not the default body (the race targets move it).
  EXPECT_GT(
      (assets.base_mesh.vertices.row(skeleton.head_vertices[0][0]).transpose() - skeleton.default_positions[0]).norm(),
      1e-3);
}

TEST(MakeHumanAssets, MacroWeightsFollowMakeHuman) {
  using namespace makehuman;
  const MacroDefinition macros = readMacroDefinition(kAssets + "/targets/macrodetails/macro.json");
  const auto age = macroLabelWeights(macros.variables.at("age"), 0.3);
  ASSERT_EQ(age.size(), 2u);
  EXPECT_EQ(age[0].first, "child");
  EXPECT_NEAR(age[0].second, 0.64, 1e-6);
  EXPECT_EQ(age[1].first, "young");
  EXPECT_NEAR(age[1].second, 0.36, 1e-6);
  const auto height = macroLabelWeights(macros.variables.at("height"), 0.25);
  ASSERT_EQ(height.size(), 2u);
  EXPECT_EQ(height[0].first, "minheight");
  EXPECT_NEAR(height[0].second, 0.5, 1e-6);
  EXPECT_NEAR(ageValueOfYears(25.0), 0.5, 1e-12);
  EXPECT_NEAR(ageValueOfYears(11.0), 0.1875, 1e-12);
  EXPECT_NEAR(ageValueOfYears(90.0), 1.0, 1e-12);
  EXPECT_NEAR(ageValueOfYears(18.0), 0.34375, 1e-12);
}

TEST(MakeHumanAssets, SamplingIsDeterministicInTheSeed) {
  using namespace makehuman;
  const auto first = sampleBodyParameters(5, 7, false, 80);
  const auto again = sampleBodyParameters(5, 7, false, 80);
  const auto other = sampleBodyParameters(5, 8, false, 80);
  for (int s = 0; s < 5; ++s) {
    EXPECT_EQ(first[s].macro.gender, again[s].macro.gender);
    EXPECT_EQ(first[s].local_values, again[s].local_values);
    EXPECT_NE(first[s].macro.gender, other[s].macro.gender);
    EXPECT_GE(first[s].macro.age, ageValueOfYears(18.0));
    EXPECT_NEAR(first[s].macro.race[0] + first[s].macro.race[1] + first[s].macro.race[2], 1.0, 1e-12);
  }
}

TEST(MakeHumanAssets, MissingAssetsFolderIsNamed) {
  MakeHumanModelOptions options;
  options.assets_directory = "/nonexistent/makehuman-assets";
  try {
    buildMakeHumanModel(options);
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), HasSubstr("/nonexistent/makehuman-assets"));
    EXPECT_THAT(error.what(), HasSubstr("HUMANFIT_ASSETS"));
  }
}

TEST(MakeHumanAssets, MalformedTargetLineNamesFileAndLine) {
  const testing::TemporaryDirectory folder("humanfit_makehuman_target_test");
  const std::string path = folder.file("malformed.target.gz");
  gzFile file = gzopen(path.c_str(), "wb");
  ASSERT_NE(file, nullptr);
  const std::string content = "12 .1 0 -.2\n13 0.5 x 0\n";
  gzwrite(file, content.data(), static_cast<unsigned>(content.size()));
  gzclose(file);
  try {
    makehuman::readTarget(path, 19158);
    FAIL() << "expected an error";
  } catch (const Error& error) {
    EXPECT_THAT(error.what(), HasSubstr(path));
    EXPECT_THAT(error.what(), HasSubstr("line 2"));
    EXPECT_THAT(error.what(), HasSubstr("13 0.5 x 0"));
  }
  // A well-formed file reads in metres.
  file = gzopen(path.c_str(), "wb");
  const std::string good = "12 .1 0 -.2\n# comment\n\n13 1.5e-1 2 0\n";
  gzwrite(file, good.data(), static_cast<unsigned>(good.size()));
  gzclose(file);
  const makehuman::Target target = makehuman::readTarget(path, 19158);
  ASSERT_EQ(target.vertices, (std::vector<int>{12, 13}));
  EXPECT_NEAR(target.offsets[0], 0.01, 1e-7);
  EXPECT_NEAR(target.offsets[2], -0.02, 1e-7);
  EXPECT_NEAR(target.offsets[3], 0.015, 1e-7);
  EXPECT_NEAR(target.offsets[4], 0.2, 1e-7);
}

}  // namespace
}  // namespace humanfit
