// The MakeHuman converter's report: the text summary and the JSON file.

#include <cstdio>
#include <fstream>
#include <ostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "humanfit/bodymodel/makehuman_model.h"
#include "humanfit/core/error.h"
#include "humanfit/core/json_file.h"

namespace humanfit {
namespace {

std::string formatted(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

std::vector<double> toVector(const Eigen::VectorXd& values) {
  return std::vector<double>(values.data(), values.data() + values.size());
}

Eigen::VectorXd toEigen(const std::vector<double>& values) {
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

}  // namespace

std::string MakeHumanModelReport::summary() const {
  std::ostringstream text;
  text << "MakeHuman body model: " << population_size << " training bodies, " << held_out_size << " held out, "
       << explained_variance.size() << " shape components\n";
  double cumulative = 0;
  text << "shape components (standard deviation, explained variance, cumulative):\n";
  for (Eigen::Index k = 0; k < explained_variance.size(); ++k) {
    cumulative += explained_variance(k);
    text << "  " << k << ": " << formatted("%.1f mm", 1000.0 * component_standard_deviations(k)) << "  "
         << formatted("%.2f%%", 100.0 * explained_variance(k)) << "  " << formatted("%.2f%%", 100.0 * cumulative)
         << "\n";
  }
  text << "joint regressor errors on the held-out bodies (mean, max):\n";
  for (const JointRegressorError& error : joint_errors) {
    text << "  " << error.joint_name << ": " << formatted("%.2f mm", 1000.0 * error.mean_error) << ", "
         << formatted("%.2f mm", 1000.0 * error.max_error) << " (" << error.target_definition << ")\n";
  }
  text << "all joints: mean " << formatted("%.2f mm", 1000.0 * mean_joint_error) << ", max "
       << formatted("%.2f mm", 1000.0 * max_joint_error) << "\n";
  return text.str();
}

void writeMakeHumanReport(const MakeHumanModelReport& report, const std::string& path) {
  nlohmann::json json;
  json["population_size"] = report.population_size;
  json["held_out_size"] = report.held_out_size;
  json["num_shape_components"] = report.explained_variance.size();
  json["explained_variance"] = toVector(report.explained_variance);
  json["component_standard_deviations_metres"] = toVector(report.component_standard_deviations);
  json["mean_joint_error_metres"] = report.mean_joint_error;
  json["max_joint_error_metres"] = report.max_joint_error;
  nlohmann::json joints = nlohmann::json::array();
  for (const JointRegressorError& error : report.joint_errors) {
    joints.push_back({{"joint", error.joint_name},
                      {"mean_error_metres", error.mean_error},
                      {"max_error_metres", error.max_error},
                      {"target_definition", error.target_definition}});
  }
  json["joint_errors"] = joints;
  writeJsonFile(path, json);
}

MakeHumanModelReport readMakeHumanReport(const std::string& path) {
  std::ifstream stream(path);
  if (!stream) throw Error("cannot open MakeHuman model report '" + path + "'");
  MakeHumanModelReport report;
  try {
    const nlohmann::json json = nlohmann::json::parse(stream);
    report.population_size = json.at("population_size").get<int>();
    report.held_out_size = json.at("held_out_size").get<int>();
    report.explained_variance = toEigen(json.at("explained_variance").get<std::vector<double>>());
    report.component_standard_deviations =
        toEigen(json.at("component_standard_deviations_metres").get<std::vector<double>>());
    report.mean_joint_error = json.at("mean_joint_error_metres").get<double>();
    report.max_joint_error = json.at("max_joint_error_metres").get<double>();
    for (const nlohmann::json& joint : json.at("joint_errors")) {
      report.joint_errors.push_back({joint.at("joint").get<std::string>(), joint.at("mean_error_metres").get<double>(),
                                     joint.at("max_error_metres").get<double>(),
                                     joint.at("target_definition").get<std::string>()});
    }
  } catch (const nlohmann::json::exception& error) {
    throw Error("MakeHuman model report '" + path + "': " + error.what());
  }
  if (report.explained_variance.size() != report.component_standard_deviations.size()) {
    throw Error("MakeHuman model report '" + path + "': " + std::to_string(report.explained_variance.size()) +
                " explained variances but " + std::to_string(report.component_standard_deviations.size()) +
                " standard deviations");
  }
  return report;
}

}  // namespace humanfit
