// Tests of body model loading, saving and validation on small random models: exact round
// trips, files in the SMPL family's own dtypes (float32, uint32 faces and kintree_table),
// default joint names, and the message of each invalid file or model.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/core/error.h"
#include "humanfit/core/npz.h"
#include "test_support/error_message.h"
#include "test_support/random_body_model.h"
#include "test_support/temporary_directory.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;
using testing::errorMessage;
using testing::randomModel;
using testing::TemporaryDirectory;

const std::vector<int> kFourJoints = {-1, 0, 1, 1};

void expectIdentical(const BodyModel& expected, const BodyModel& actual) {
  EXPECT_EQ(actual.template_vertices, expected.template_vertices);
  EXPECT_EQ(actual.faces, expected.faces);
  EXPECT_EQ(actual.shape_directions, expected.shape_directions);
  EXPECT_EQ(actual.pose_directions, expected.pose_directions);
  EXPECT_EQ(Eigen::MatrixXd(actual.skinning_weights), Eigen::MatrixXd(expected.skinning_weights));
  EXPECT_EQ(Eigen::MatrixXd(actual.joint_regressor), Eigen::MatrixXd(expected.joint_regressor));
  EXPECT_EQ(actual.skinning_weights.nonZeros(), expected.skinning_weights.nonZeros());
  EXPECT_EQ(actual.joint_regressor.nonZeros(), expected.joint_regressor.nonZeros());
  EXPECT_EQ(actual.parents, expected.parents);
  EXPECT_EQ(actual.joint_names, expected.joint_names);
  EXPECT_EQ(actual.mirror, expected.mirror);
  EXPECT_EQ(actual.shape_standard_deviations, expected.shape_standard_deviations);
  EXPECT_EQ(actual.shape_explained_variance, expected.shape_explained_variance);
}

// Saves `model`, lets `edit` change the file's arrays, writes them back and returns the
// message of loading the result.
std::string loadErrorAfterEdit(const BodyModel& model,
                               const std::function<void(std::map<std::string, NpyArray>&)>& edit) {
  TemporaryDirectory folder;
  const std::string path = folder.file("model.npz");
  saveBodyModel(model, path);
  auto arrays = readNpz(path);
  edit(arrays);
  writeNpz(path, arrays);
  return errorMessage([&] { loadBodyModel(path); });
}

// Validation message of `model` after `edit`.
std::string validationErrorAfter(std::function<void(BodyModel&)> edit) {
  BodyModel model = randomModel(kFourJoints);
  edit(model);
  return errorMessage([&] { validateBodyModel(model, "test model"); });
}

// ---- round trips ---------------------------------------------------------------------

TEST(ModelIo, SaveThenLoadIsExact) {
  TemporaryDirectory folder;
  const BodyModel model = randomModel(kFourJoints);
  ASSERT_NO_THROW(validateBodyModel(model));
  const std::string path = folder.file("model.npz");
  saveBodyModel(model, path);
  const BodyModel loaded = loadBodyModel(path);
  expectIdentical(model, loaded);
  EXPECT_TRUE(loaded.hasPoseBlendShapes());
  EXPECT_EQ(folder.fileNames(), std::vector<std::string>{"model.npz"});
}

TEST(ModelIo, SavedFileHasTheDocumentedLayout) {
  TemporaryDirectory folder;
  const BodyModel model = randomModel(kFourJoints, 50, 3, /*pose_blend_shapes=*/false);
  const std::string path = folder.file("model.npz");
  saveBodyModel(model, path);
  const auto arrays = readNpz(path);
  using Shape = std::vector<std::size_t>;
  EXPECT_EQ(arrays.count("posedirs"), 0u);  // omitted without pose blend shapes
  EXPECT_EQ(arrays.at("v_template").shape, (Shape{50, 3}));
  EXPECT_EQ(arrays.at("shapedirs").shape, (Shape{50, 3, 3}));
  EXPECT_EQ(arrays.at("J_regressor").shape, (Shape{4, 50}));
  EXPECT_EQ(arrays.at("weights").shape, (Shape{50, 4}));
  EXPECT_EQ(arrays.at("f").type, NpyArray::Type::Int32);
  EXPECT_EQ(arrays.at("kintree_table").type, NpyArray::Type::Int64);
  EXPECT_EQ(arrays.at("kintree_table").numbers, (std::vector<double>{-1, 0, 1, 1, 0, 1, 2, 3}));
  EXPECT_EQ(arrays.at("joint_names").type, NpyArray::Type::Unicode);
  // shapedirs[i][c][k] is S(3i + c, k).
  EXPECT_EQ(arrays.at("shapedirs").numbers[(7 * 3 + 2) * 3 + 1], model.shape_directions(3 * 7 + 2, 1));

  const BodyModel loaded = loadBodyModel(path);
  EXPECT_FALSE(loaded.hasPoseBlendShapes());
  EXPECT_EQ(loaded.pose_directions.rows(), 150);
  expectIdentical(model, loaded);
}

// The SMPL family's dtypes: float32 arrays, uint32 faces, a uint32 kintree_table whose
// root parent is 4294967295, and no humanfit extras.
TEST(ModelIo, LoadsFloat32FilesWithUint32RootParent) {
  TemporaryDirectory folder;
  const BodyModel model = randomModel(kFourJoints);
  const std::string path = folder.file("smpl_style.npz");
  saveBodyModel(model, path);
  auto arrays = readNpz(path);
  for (const char* key : {"v_template", "shapedirs", "posedirs", "J_regressor", "weights"}) {
    arrays.at(key).type = NpyArray::Type::Float32;
  }
  arrays.at("f").type = NpyArray::Type::UInt32;
  arrays.at("kintree_table").type = NpyArray::Type::UInt32;
  arrays.at("kintree_table").numbers[0] = 4294967295.0;
  arrays.erase("joint_names");
  arrays.erase("mirror");
  arrays.erase("shape_std");
  arrays.erase("shape_explained_variance");
  writeNpz(path, arrays);

  const BodyModel loaded = loadBodyModel(path);
  EXPECT_EQ(loaded.parents, kFourJoints);
  EXPECT_EQ(loaded.faces, model.faces);
  EXPECT_EQ(loaded.joint_names, (std::vector<std::string>{"joint_0", "joint_1", "joint_2", "joint_3"}));
  EXPECT_TRUE(loaded.mirror.empty());
  EXPECT_EQ(loaded.shape_standard_deviations.size(), 0);
  // float32 keeps ~7 significant digits.
  EXPECT_LT((loaded.template_vertices - model.template_vertices).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((loaded.shape_directions - model.shape_directions).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((Eigen::MatrixXd(loaded.skinning_weights) - Eigen::MatrixXd(model.skinning_weights)).cwiseAbs().maxCoeff(),
            1e-7);
  EXPECT_EQ(static_cast<float>(loaded.pose_directions(5, 6)), static_cast<float>(model.pose_directions(5, 6)));
}

TEST(ModelIo, KintreeIdsMapToColumnsAsInSmpl) {
  const BodyModel model = randomModel(kFourJoints);
  TemporaryDirectory folder;
  const std::string path = folder.file("ids.npz");
  saveBodyModel(model, path);
  auto arrays = readNpz(path);
  // Joint ids 10..13 in columns 0..3; parents given by id, the root's as -1 (int64).
  arrays.at("kintree_table").numbers = {-1, 10, 11, 11, 10, 11, 12, 13};
  writeNpz(path, arrays);
  EXPECT_EQ(loadBodyModel(path).parents, kFourJoints);

  arrays.at("kintree_table").numbers = {-1, 10, 11, 11, 10, 11, 11, 13};
  writeNpz(path, arrays);
  EXPECT_THAT(errorMessage([&] { loadBodyModel(path); }),
              HasSubstr("'kintree_table' row 1 lists joint id 11 twice (columns 1 and 2)"));
}

TEST(ModelIo, StandardSmplJointNamesWhenTheTreeMatches) {
  const std::vector<int> smpl_parents = {-1, 0, 0, 0,  1,  2,  3,  4,  5,  6,  7,  8,
                                         9,  9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21};
  TemporaryDirectory folder;
  const std::string path = folder.file("smpl.npz");
  saveBodyModel(randomModel(smpl_parents, 60, 2, false), path);
  auto arrays = readNpz(path);
  arrays.erase("joint_names");
  writeNpz(path, arrays);
  BodyModel loaded = loadBodyModel(path);
  ASSERT_EQ(loaded.joint_names.size(), 24u);
  EXPECT_EQ(loaded.joint_names[0], "pelvis");
  EXPECT_EQ(loaded.joint_names[15], "head");
  EXPECT_EQ(loaded.joint_names[23], "right_hand");
  EXPECT_EQ(loaded.jointIndex("left_knee"), 4);

  // Another tree of 24 joints gets generic names.
  std::vector<int> chain(24);
  for (int joint = 0; joint < 24; ++joint) chain[joint] = joint - 1;
  saveBodyModel(randomModel(chain, 60, 2, false), path);
  arrays = readNpz(path);
  arrays.erase("joint_names");
  writeNpz(path, arrays);
  loaded = loadBodyModel(path);
  EXPECT_EQ(loaded.joint_names[23], "joint_23");
}

TEST(ModelIo, ZeroShapeComponentsAndUnknownKeys) {
  TemporaryDirectory folder;
  const std::string path = folder.file("noshape.npz");
  BodyModel model = randomModel(kFourJoints, 20, 0, true);
  saveBodyModel(model, path);
  auto arrays = readNpz(path);
  NpyArray extra;
  extra.type = NpyArray::Type::Int64;
  extra.shape = {2};
  extra.numbers = {1, 2};
  arrays["lmk_faces_idx"] = extra;
  writeNpz(path, arrays);
  const BodyModel loaded = loadBodyModel(path);
  EXPECT_EQ(loaded.numShapeComponents(), 0);
  EXPECT_EQ(loaded.shape_directions.rows(), 60);
  expectIdentical(model, loaded);
}

TEST(ModelIo, TemplateMeshJointIndexAndDefaultPath) {
  const BodyModel model = randomModel(kFourJoints);
  const TriangleMesh mesh = templateMesh(model);
  EXPECT_EQ(mesh.vertices, model.template_vertices);
  EXPECT_EQ(mesh.faces, model.faces);
  EXPECT_FALSE(mesh.hasNormals());
  EXPECT_EQ(model.jointIndex("joint_3"), 3);
  EXPECT_THAT(errorMessage([&] { model.jointIndex("elbow"); }),
              HasSubstr("no joint named 'elbow'; the model's joints are: joint_0, th\xc3\xafgh_l, joint_2, joint_3"));

  // Restore the caller's HUMANFIT_MODEL afterwards: other tests in this process may use it.
  const char* original = std::getenv("HUMANFIT_MODEL");
  const std::string saved = original ? original : "";
  const bool had_value = original != nullptr;
  ::setenv("HUMANFIT_MODEL", "/data/my_smpl.npz", 1);
  EXPECT_EQ(defaultModelPath(), "/data/my_smpl.npz");
  EXPECT_EQ(modelPathOrDefault("given.npz"), "given.npz");
  EXPECT_THAT(errorMessage([] { modelPathOrDefault(""); }),
              HasSubstr("the model named by HUMANFIT_MODEL, '/data/my_smpl.npz', does not exist"));
  // Unset or empty: the first of the locations that exists. This test program is not
  // installed, so nothing is beside it, and the build tree's model comes first after that.
  const std::vector<std::string> locations = defaultModelLocations();
  ASSERT_EQ(locations.size(), 3u);
  EXPECT_THAT(locations[0], HasSubstr("share/humanfit/humanfit-default.npz"));
  EXPECT_FALSE(std::filesystem::exists(locations[0])) << locations[0];
  EXPECT_EQ(locations[1], HUMANFIT_TEST_DEFAULT_MODEL);
  EXPECT_THAT(locations[2], HasSubstr("share/humanfit/humanfit-default.npz"));
  for (const char* value : std::array<const char*, 2>{"", nullptr}) {
    if (value != nullptr) {
      ::setenv("HUMANFIT_MODEL", value, 1);
    } else {
      ::unsetenv("HUMANFIT_MODEL");
    }
    if (std::filesystem::exists(HUMANFIT_TEST_DEFAULT_MODEL)) {
      EXPECT_EQ(defaultModelPath(), HUMANFIT_TEST_DEFAULT_MODEL);
    } else if (!std::filesystem::exists(locations[2])) {
      const std::string message = errorMessage([] { defaultModelPath(); });
      for (const std::string& location : locations) EXPECT_THAT(message, HasSubstr(location));
    }
  }
  if (had_value) ::setenv("HUMANFIT_MODEL", saved.c_str(), 1);
}

TEST(ModelIo, DominantJointIsEachVertexsLargestWeight) {
  BodyModel model = randomModel(kFourJoints, 4);
  Eigen::MatrixXd weights(4, 4);
  weights << 0.1, 0.2, 0.3, 0.4,  //
      0.0, 0.6, 0.4, 0.0,         //
      1.0, 0.0, 0.0, 0.0,         //
      0.0, 0.0, 0.5, 0.5;         // a tie keeps the first
  model.skinning_weights = weights.sparseView();
  EXPECT_EQ(dominantJoints(model), (std::vector<int>{3, 1, 0, 2}));
}

// ---- file errors ---------------------------------------------------------------------

TEST(ModelIoErrors, MissingKeyListsThePresentOnes) {
  const std::string message =
      loadErrorAfterEdit(randomModel(kFourJoints), [](auto& arrays) { arrays.erase("weights"); });
  EXPECT_THAT(message, HasSubstr("model.npz: no array 'weights', which a body model needs; the file holds: "
                                 "J_regressor, f, joint_names, kintree_table, mirror, posedirs, "
                                 "shape_explained_variance, shape_std, shapedirs, v_template"));
}

TEST(ModelIoErrors, WrongShapesAndTypes) {
  const BodyModel model = randomModel(kFourJoints);
  EXPECT_THAT(loadErrorAfterEdit(model,
                                 [](auto& arrays) {
                                   arrays.at("v_template").shape = {25, 6};
                                 }),
              HasSubstr("'v_template' is 25x6 float64; expected numbers of shape (V, 3)"));
  EXPECT_THAT(loadErrorAfterEdit(model,
                                 [](auto& arrays) {
                                   NpyArray& shapes = arrays.at("shapedirs");
                                   shapes.shape[0] = 49;
                                   shapes.numbers.resize(49 * 3 * 3);
                                 }),
              HasSubstr("shape directions (shapedirs) has 49 rows of vertices but the template (v_template) has 50"));
  EXPECT_THAT(loadErrorAfterEdit(model,
                                 [](auto& arrays) {
                                   NpyArray& poses = arrays.at("posedirs");
                                   poses.shape[2] = 10;
                                   poses.numbers.resize(50 * 3 * 10);
                                 }),
              HasSubstr("pose directions (posedirs) have 10 columns; expected 9 x (4 joints - 1) = 27"));
  EXPECT_THAT(loadErrorAfterEdit(model,
                                 [](auto& arrays) {
                                   NpyArray& weights = arrays.at("weights");
                                   weights.shape = {50, 3};
                                   weights.numbers.resize(150, 1.0 / 3.0);
                                 }),
              HasSubstr("skinning weights (weights) are 50x3; expected 50 vertices x 4 joints"));
  EXPECT_THAT(loadErrorAfterEdit(model,
                                 [](auto& arrays) {
                                   NpyArray& regressor = arrays.at("J_regressor");
                                   regressor.shape = {4, 49};
                                   regressor.numbers.resize(4 * 49);
                                 }),
              HasSubstr("the joint regressor (J_regressor) is 4x49; expected 4 joints x 50 vertices"));
  EXPECT_THAT(loadErrorAfterEdit(model,
                                 [](auto& arrays) {
                                   arrays.at("f").type = NpyArray::Type::Float64;
                                   arrays.at("f").numbers[4] = 2.5;
                                 }),
              HasSubstr("'f' element 4 is 2.5; expected an integer index"));
  EXPECT_THAT(loadErrorAfterEdit(model,
                                 [](auto& arrays) {
                                   arrays.at("joint_names").strings.pop_back();
                                   arrays.at("joint_names").shape = {3};
                                 }),
              HasSubstr("there are 3 joint names (joint_names) for 4 joints"));
  EXPECT_THAT(loadErrorAfterEdit(model,
                                 [](auto& arrays) {
                                   NpyArray numbers;
                                   numbers.shape = {4};
                                   numbers.numbers = {1, 2, 3, 4};
                                   arrays["joint_names"] = numbers;
                                 }),
              HasSubstr("'joint_names' is 4 float64; expected (J,) strings"));
}

TEST(ModelIoErrors, ParentAfterChild) {
  const std::string message = loadErrorAfterEdit(randomModel(kFourJoints), [](auto& arrays) {
    arrays.at("kintree_table").numbers[2] = 3;  // joint 2's parent becomes joint 3
  });
  EXPECT_THAT(message, HasSubstr("model.npz: parent of joint 2 is 3 (must be a lower index"));
}

TEST(ModelIoErrors, WeightRowNotSummingToOne) {
  const std::string message = loadErrorAfterEdit(randomModel(kFourJoints), [](auto& arrays) {
    NpyArray& weights = arrays.at("weights");
    const double sum = weights.numbers[17 * 4] + weights.numbers[17 * 4 + 1] + weights.numbers[17 * 4 + 2] +
                       weights.numbers[17 * 4 + 3];
    for (int joint = 0; joint < 4; ++joint) weights.numbers[17 * 4 + joint] *= 0.93 / sum;
  });
  EXPECT_THAT(message, HasSubstr("skinning weights (weights) row 17 sums to 0.93 (expected 1 within 0.0001)"));
}

TEST(ModelIoErrors, FaceOutOfRange) {
  const std::string message =
      loadErrorAfterEdit(randomModel(kFourJoints), [](auto& arrays) { arrays.at("f").numbers[12 * 3 + 1] = 7000; });
  EXPECT_THAT(message, HasSubstr("face 12 (f) refers to vertex 7000 of 50"));
}

TEST(ModelIoErrors, SaveToAnUnwritableFolderLeavesNothing) {
  TemporaryDirectory folder;
  { std::ofstream(folder.file("not_a_folder")) << "x"; }
  const std::string path = folder.file("not_a_folder") + "/model.npz";
  EXPECT_THAT(errorMessage([&] { saveBodyModel(randomModel(kFourJoints), path); }), HasSubstr(path));
  EXPECT_EQ(folder.fileNames(), std::vector<std::string>{"not_a_folder"});
}

TEST(ModelIoErrors, InvalidModelIsNotSaved) {
  TemporaryDirectory folder;
  BodyModel model = randomModel(kFourJoints);
  model.parents[3] = 3;
  const std::string path = folder.file("model.npz");
  EXPECT_THAT(errorMessage([&] { saveBodyModel(model, path); }),
              HasSubstr("cannot save " + path + ": the model is invalid: parent of joint 3 is 3"));
  EXPECT_TRUE(folder.fileNames().empty());
}

// ---- validation ----------------------------------------------------------------------

TEST(Validation, ReportsEachBrokenInvariant) {
  EXPECT_THAT(validationErrorAfter([](BodyModel& m) { m.skinning_weights.coeffRef(3, 2) = -0.1; }),
              HasSubstr("test model: skinning weights (weights) have a negative entry -0.1 at vertex 3, joint 2"));
  EXPECT_THAT(validationErrorAfter([](BodyModel& m) {
                for (SparseMatrixRowMajor::InnerIterator it(m.joint_regressor, 3); it; ++it) it.valueRef() = 0.0;
                m.joint_regressor.prune(0.0);
              }),
              HasSubstr("J_regressor row 3 sums to 0 (expected 1 within 0.001"));
  EXPECT_THAT(validationErrorAfter([](BodyModel& m) { m.template_vertices(9, 1) = std::nan(""); }),
              HasSubstr("the template (v_template) has a non-finite value nan at vertex 9, coordinate 1"));
  EXPECT_THAT(validationErrorAfter([](BodyModel& m) { m.shape_directions(4, 2) = INFINITY; }),
              HasSubstr("shape directions (shapedirs) has a non-finite value inf at row 4, component 2"));
  EXPECT_THAT(validationErrorAfter([](BodyModel& m) { m.parents[0] = 2; }),
              HasSubstr("joint 0 must be the root (parent -1) but its parent is 2"));
  EXPECT_THAT(validationErrorAfter([](BodyModel& m) { m.parents[2] = -1; }),
              HasSubstr("joint 2 has no parent (kintree_table); only joint 0, the root, may have none"));
  EXPECT_THAT(validationErrorAfter([](BodyModel& m) { m.faces(5, 0) = -1; }),
              HasSubstr("face 5 (f) refers to vertex -1 of 50"));
  EXPECT_THAT(validationErrorAfter([](BodyModel& m) { m.joint_names[3] = "joint_0"; }),
              HasSubstr("joints 0 and 3 are both named 'joint_0'"));
  EXPECT_THAT(validationErrorAfter([](BodyModel& m) { m.mirror[7] = 50; }),
              HasSubstr("the mirror of vertex 7 (mirror) is vertex 50 of 50"));
  EXPECT_THAT(validationErrorAfter([](BodyModel& m) { m.mirror.pop_back(); }),
              HasSubstr("the mirror map (mirror) has 49 entries for 50 vertices"));
  EXPECT_THAT(validationErrorAfter([](BodyModel& m) { m.shape_standard_deviations.resize(2); }),
              HasSubstr("shape standard deviations (shape_std) have 2 entries for 3 shape components"));
  EXPECT_THAT(validationErrorAfter([](BodyModel& m) { m.shape_directions.conservativeResize(149, 3); }),
              HasSubstr("shape directions (shapedirs) has 149 rows; expected 3 per vertex = 150"));
  EXPECT_THAT(validationErrorAfter([](BodyModel& m) { m.template_vertices.resize(0, 3); }),
              HasSubstr("the template (v_template) has no vertices"));
}

}  // namespace
}  // namespace humanfit
