#pragma once
// What the `humanfit register` tests share: the default model, the command line with it,
// and reading a report back.
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "humanfit/bodymodel/model_io.h"

namespace humanfit::testing {

inline const BodyModel& registerTestModel() {
  static const BodyModel model = loadBodyModel(HUMANFIT_TEST_DEFAULT_MODEL);
  return model;
}

inline std::string registerCommand(const std::string& arguments) {
  return std::string("'") + HUMANFIT_TEST_CLI + "' register --model '" + HUMANFIT_TEST_DEFAULT_MODEL + "' " + arguments;
}

inline nlohmann::json readJson(const std::string& path) {
  std::ifstream file(path);
  return nlohmann::json::parse(file);
}

}  // namespace humanfit::testing
