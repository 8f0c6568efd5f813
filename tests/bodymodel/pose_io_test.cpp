// Pose files, shape lists and body-parameter JSON: round trips and error messages.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/pose_io.h"
#include "test_support/default_model_test.h"
#include "test_support/error_message.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

class PoseIoTest : public testing::DefaultModelTest {
 protected:
  static void SetUpTestSuite() {
    if (testing::haveDefaultModel()) model_ = new BodyModel(loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL));
  }
  static void TearDownTestSuite() {
    delete model_;
    model_ = nullptr;
  }
  static BodyModel* model_;
};
BodyModel* PoseIoTest::model_ = nullptr;

TEST_F(PoseIoTest, PoseJsonSetsNamedJointsOnly) {
  const Eigen::VectorXd pose = parsePoseJson(*model_, R"({"calf_l": [1, 0, 0.5], "head": [0, -0.25, 0]})", "test");
  ASSERT_EQ(pose.size(), 3 * model_->numJoints());
  EXPECT_EQ(pose.segment<3>(3 * model_->jointIndex("calf_l")), Eigen::Vector3d(1, 0, 0.5));
  EXPECT_EQ(pose.segment<3>(3 * model_->jointIndex("head")), Eigen::Vector3d(0, -0.25, 0));
  EXPECT_EQ(pose.cwiseAbs().sum(), 1.75);
}

TEST_F(PoseIoTest, PoseJsonErrorsNameTheProblem) {
  const auto error = [&](const std::string& text) {
    return testing::errorMessage([&] { parsePoseJson(*model_, text, "pose.json"); });
  };
  EXPECT_THAT(error("{"), HasSubstr("pose.json: not valid JSON"));
  EXPECT_THAT(error("[1, 2, 3]"), HasSubstr("expected a JSON object"));
  EXPECT_THAT(error(R"({"knee": [1, 0, 0]})"), HasSubstr("no joint named 'knee'"));
  EXPECT_THAT(error(R"({"calf_l": [1, 0]})"), HasSubstr("'calf_l' must be an array of 3 numbers"));
  EXPECT_THAT(error(R"({"calf_l": [1, "x", 0]})"), HasSubstr("component 1 is not a finite number"));
}

TEST_F(PoseIoTest, ShapeListParsesAndRefusesBadValues) {
  EXPECT_EQ(parseShapeList(*model_, "1.5, -0.5,0"), Eigen::Vector3d(1.5, -0.5, 0));
  EXPECT_THAT(testing::errorMessage([&] { parseShapeList(*model_, "1,abc"); }), HasSubstr("shape value 2 ('abc')"));
  EXPECT_THAT(testing::errorMessage([&] { parseShapeList(*model_, "1,nan"); }), HasSubstr("not a finite number"));
  std::string list = "0";
  for (int k = 0; k < model_->numShapeComponents(); ++k) list += ",0";
  EXPECT_THAT(testing::errorMessage([&] { parseShapeList(*model_, list); }),
              HasSubstr("shape values given but the model has"));
}

TEST_F(PoseIoTest, BodyParametersJsonRoundTripsExactly) {
  BodyParameters parameters = BodyParameters::restPose(*model_);
  for (Eigen::Index i = 0; i < parameters.pose.size(); ++i) parameters.pose[i] = 0.01 * std::sin(3.0 * i);
  parameters.shape[0] = 1.25;
  parameters.shape[7] = -0.125;
  parameters.translation = Eigen::Vector3d(0.1, -0.2, 3.0);
  parameters.scale = 1.05;
  const nlohmann::json json = bodyParametersToJson(*model_, parameters);
  EXPECT_EQ(json.at("pose").size(), static_cast<std::size_t>(model_->numJoints()));
  EXPECT_TRUE(json.at("pose").contains("thigh_r"));
  const BodyParameters read_back = bodyParametersFromJson(*model_, nlohmann::json::parse(json.dump()), "params.json");
  EXPECT_EQ(read_back.shape, parameters.shape);
  EXPECT_EQ(read_back.pose, parameters.pose);
  EXPECT_EQ(read_back.translation, parameters.translation);
  EXPECT_EQ(read_back.scale, parameters.scale);
}

TEST_F(PoseIoTest, BodyParametersJsonErrorsNameTheField) {
  const auto error = [&](const char* text) {
    return testing::errorMessage([&] { bodyParametersFromJson(*model_, nlohmann::json::parse(text), "params.json"); });
  };
  EXPECT_THAT(error(R"({"translation": [1, 2]})"), HasSubstr("params.json: \"translation\" must hold 3 numbers"));
  EXPECT_THAT(error(R"({"scale": -1})"), HasSubstr("\"scale\" must be a positive number"));
  EXPECT_THAT(error(R"({"shape": [1, "a"]})"), HasSubstr("\"shape\" holds a value that is not a finite number"));
  EXPECT_THAT(error(R"({"pose": {"elbow": [0, 0, 0]}})"), HasSubstr("no joint named 'elbow'"));
}

}  // namespace
}  // namespace humanfit
