#include "humanfit/bodymodel/pose_io.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "humanfit/bodymodel/internal/json_document.h"
#include "humanfit/core/error.h"

namespace humanfit {

namespace {

Eigen::VectorXd poseFromJson(const BodyModel& model, const nlohmann::json& document, const std::string& source) {
  if (!document.is_object()) {
    throw Error(source + ": expected a JSON object mapping joint names to [x, y, z] axis-angle values");
  }
  Eigen::VectorXd pose = Eigen::VectorXd::Zero(3 * model.numJoints());
  for (const auto& [name, value] : document.items()) {
    int joint = -1;
    try {
      joint = model.jointIndex(name);
    } catch (const Error& error) {
      throw Error(source + ": " + error.what());
    }
    if (!value.is_array() || value.size() != 3) {
      throw Error(source + ": joint '" + name + "' must be an array of 3 numbers (axis-angle, radians)");
    }
    for (int c = 0; c < 3; ++c) {
      if (!value[c].is_number() || !std::isfinite(value[c].get<double>())) {
        throw Error(source + ": joint '" + name + "' component " + std::to_string(c) + " is not a finite number");
      }
      pose[3 * joint + c] = value[c].get<double>();
    }
  }
  return pose;
}

nlohmann::json vectorJson(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

std::vector<double> finiteNumbers(const nlohmann::json& value, const std::string& what) {
  if (!value.is_array()) throw Error(what + " must be an array of numbers");
  std::vector<double> numbers;
  for (const nlohmann::json& item : value) {
    if (!item.is_number() || !std::isfinite(item.get<double>()))
      throw Error(what + " holds a value that is not a finite number");
    numbers.push_back(item.get<double>());
  }
  return numbers;
}

}  // namespace

Eigen::VectorXd parsePoseJson(const BodyModel& model, const std::string& text, const std::string& source) {
  return poseFromJson(model, internal::parseJsonDocument(text, source), source);
}

nlohmann::json bodyParametersToJson(const BodyModel& model, const BodyParameters& parameters) {
  nlohmann::json json;
  json["shape"] = std::vector<double>(parameters.shape.data(), parameters.shape.data() + parameters.shape.size());
  nlohmann::json pose = nlohmann::json::object();
  for (int k = 0; k < model.numJoints(); ++k)
    pose[model.joint_names[k]] = vectorJson(parameters.pose.segment<3>(3 * k));
  json["pose"] = pose;
  json["translation"] = vectorJson(parameters.translation);
  json["scale"] = parameters.scale;
  return json;
}

BodyParameters bodyParametersFromJson(const BodyModel& model, const nlohmann::json& json, const std::string& source) {
  if (!json.is_object()) throw Error(source + ": expected a JSON object with shape, pose, translation, scale");
  BodyParameters parameters = BodyParameters::restPose(model);
  if (json.contains("shape")) {
    const std::vector<double> shape = finiteNumbers(json["shape"], source + ": \"shape\"");
    if (static_cast<int>(shape.size()) > model.numShapeComponents()) {
      throw Error(source + ": " + std::to_string(shape.size()) + " shape values but the model has " +
                  std::to_string(model.numShapeComponents()) + " shape components");
    }
    parameters.shape = Eigen::Map<const Eigen::VectorXd>(shape.data(), static_cast<Eigen::Index>(shape.size()));
  }
  if (json.contains("pose")) parameters.pose = poseFromJson(model, json["pose"], source + ": \"pose\"");
  if (json.contains("translation")) {
    const std::vector<double> translation = finiteNumbers(json["translation"], source + ": \"translation\"");
    if (translation.size() != 3) throw Error(source + ": \"translation\" must hold 3 numbers");
    parameters.translation = Eigen::Vector3d(translation[0], translation[1], translation[2]);
  }
  if (json.contains("scale")) {
    if (!json["scale"].is_number() || !(json["scale"].get<double>() > 0)) {
      throw Error(source + ": \"scale\" must be a positive number");
    }
    parameters.scale = json["scale"].get<double>();
  }
  return parameters;
}

Eigen::VectorXd readPoseJson(const BodyModel& model, const std::string& path) {
  std::ifstream file(path);
  if (!file) throw Error("cannot open pose file '" + path + "'");
  std::stringstream buffer;
  buffer << file.rdbuf();
  return parsePoseJson(model, buffer.str(), path);
}

Eigen::VectorXd parseShapeList(const BodyModel& model, const std::string& list) {
  std::vector<double> values;
  std::stringstream stream(list);
  std::string item;
  while (std::getline(stream, item, ',')) {
    std::size_t used = 0;
    double value = 0;
    try {
      value = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < item.size() && std::isspace(static_cast<unsigned char>(item[used]))) ++used;
    if (used == 0 || used != item.size() || !std::isfinite(value)) {
      throw Error("shape value " + std::to_string(values.size() + 1) + " ('" + item +
                  "') is not a finite number; give comma-separated betas such as 1.5,-0.5,0");
    }
    values.push_back(value);
  }
  if (static_cast<int>(values.size()) > model.numShapeComponents()) {
    throw Error(std::to_string(values.size()) + " shape values given but the model has " +
                std::to_string(model.numShapeComponents()) + " shape components");
  }
  return Eigen::Map<Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

}  // namespace humanfit
