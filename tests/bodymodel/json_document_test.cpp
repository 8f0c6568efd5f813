// Users' JSON files: nesting beyond kMaxJsonDepth is refused while parsing, with a message,
// instead of a stack overflow when the value is later printed or read; and the readers
// built on it (pose files) refuse such files the same way.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "humanfit/bodymodel/internal/json_document.h"
#include "humanfit/bodymodel/pose_io.h"
#include "test_support/error_message.h"
#include "test_support/random_body_model.h"

namespace humanfit {
namespace {

using ::testing::HasSubstr;

std::string nestedArrays(int depth) { return std::string(depth, '[') + std::string(depth, ']'); }

TEST(JsonDocument, NestingUpToTheLimitParses) {
  const nlohmann::json document = internal::parseJsonDocument(nestedArrays(internal::kMaxJsonDepth), "a.json");
  EXPECT_TRUE(document.is_array());
  EXPECT_EQ(internal::parseJsonDocument("{\"a\": [1, {\"b\": 2}]}", "a.json")["a"][1]["b"], 2);
}

TEST(JsonDocument, DeeperNestingIsRefusedWhileParsing) {
  for (const int depth : {internal::kMaxJsonDepth + 1, 1000000}) {
    SCOPED_TRACE(depth);
    EXPECT_THAT(testing::errorMessage([&] { internal::parseJsonDocument(nestedArrays(depth), "deep.json"); }),
                HasSubstr("deep.json: not valid JSON: arrays and objects nest more than 64 levels deep"));
  }
  std::string nested_objects;
  for (int level = 0; level < 100000; ++level) nested_objects += "{\"a\":";
  nested_objects += "1" + std::string(100000, '}');
  EXPECT_THAT(testing::errorMessage([&] { internal::parseJsonDocument(nested_objects, "deep.json"); }),
              HasSubstr("nest more than 64 levels deep"));
}

TEST(JsonDocument, InvalidTextNamesTheSource) {
  EXPECT_THAT(testing::errorMessage([&] { internal::parseJsonDocument("{", "a.json"); }),
              HasSubstr("a.json: not valid JSON: "));
}

TEST(JsonDocument, APoseFileNestedAMillionLevelsDeepIsRefused) {
  const BodyModel model = testing::randomModel({-1, 0, 1});
  const std::string pose = "{\"joint_0\": " + nestedArrays(1000000) + "}";
  EXPECT_THAT(testing::errorMessage([&] { parsePoseJson(model, pose, "pose.json"); }),
              HasSubstr("pose.json: not valid JSON: arrays and objects nest more than 64 levels deep"));
}

}  // namespace
}  // namespace humanfit
