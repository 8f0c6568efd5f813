// Pose priors estimated from example poses, and their JSON files (pose_prior.h).
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "humanfit/bodymodel/pose_prior.h"
#include "humanfit/bodymodel/internal/json_document.h"
#include "humanfit/core/error.h"
#include "humanfit/core/json_file.h"

namespace humanfit {

GaussianPosePrior estimatePosePrior(const std::vector<Eigen::VectorXd>& poses, double minimum_standard_deviation) {
  if (poses.size() < 2)
    throw Error("estimatePosePrior: at least two poses are needed, got " + std::to_string(poses.size()));
  if (!(minimum_standard_deviation > 0) || !std::isfinite(minimum_standard_deviation)) {
    throw Error("estimatePosePrior: the minimum standard deviation must be positive");
  }
  const Eigen::Index n = poses.front().size();
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(n);
  for (const Eigen::VectorXd& pose : poses) {
    if (pose.size() != n) throw Error("estimatePosePrior: poses of different sizes");
    mean += pose;
  }
  mean /= static_cast<double>(poses.size());
  Eigen::VectorXd variances = Eigen::VectorXd::Zero(n);
  for (const Eigen::VectorXd& pose : poses) variances += (pose - mean).array().square().matrix();
  variances /= static_cast<double>(poses.size() - 1);
  variances = variances.cwiseMax(minimum_standard_deviation * minimum_standard_deviation);
  mean.head<3>().setZero();
  variances.head<3>().setOnes();
  return GaussianPosePrior::fromVariances(mean, variances);
}

void writePosePriorJson(const BodyModel& model, const GaussianPosePrior& prior, const std::string& path) {
  const Eigen::MatrixXd& information = prior.squareRootInformation();
  if (prior.numPoseValues() != 3 * model.numJoints()) throw Error(path + ": the prior is not for this model's joints");
  const Eigen::MatrixXd off_diagonal = information.triangularView<Eigen::StrictlyUpper>();
  if (!off_diagonal.isZero(0)) throw Error(path + ": only a diagonal pose prior can be written");
  nlohmann::json mean = nlohmann::json::object(), deviation = nlohmann::json::object();
  for (int k = 1; k < model.numJoints(); ++k) {
    nlohmann::json m = nlohmann::json::array(), d = nlohmann::json::array();
    for (int c = 0; c < 3; ++c) {
      m.push_back(prior.mean()[3 * k + c]);
      d.push_back(1.0 / information(3 * k + c, 3 * k + c));
    }
    mean[model.joint_names[k]] = m;
    deviation[model.joint_names[k]] = d;
  }
  const nlohmann::json document = {{"mean", mean}, {"standard_deviation", deviation}};
  writeJsonFile(path, document);
}

GaussianPosePrior readPosePriorJson(const BodyModel& model, const std::string& path) {
  std::ifstream stream(path);
  if (!stream) throw Error(path + ": cannot open the pose prior file");
  std::ostringstream text;
  text << stream.rdbuf();
  const nlohmann::json document = internal::parseJsonDocument(text.str(), path);
  const int n = 3 * model.numJoints();
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(n), variances = Eigen::VectorXd::Ones(n);
  for (const char* key : {"mean", "standard_deviation"}) {
    if (!document.is_object() || !document.contains(key) || !document[key].is_object()) {
      throw Error(path + ": expected an object \"" + std::string(key) + "\" mapping joint names to 3 numbers");
    }
    const nlohmann::json& values = document[key];
    for (const auto& item : values.items()) {
      bool known = false;
      for (int k = 1; k < model.numJoints(); ++k) known = known || model.joint_names[k] == item.key();
      if (!known)
        throw Error(path + ": \"" + key + "\" names \"" + item.key() + "\", not a non-root joint of the model");
    }
    for (int k = 1; k < model.numJoints(); ++k) {
      const std::string where = path + ": " + key + "[\"" + model.joint_names[k] + "\"]";
      if (!values.contains(model.joint_names[k])) throw Error(where + " is missing");
      const nlohmann::json& triple = values[model.joint_names[k]];
      if (!triple.is_array() || triple.size() != 3) throw Error(where + " must be 3 numbers");
      for (int c = 0; c < 3; ++c) {
        if (!triple[c].is_number() || !std::isfinite(triple[c].get<double>()))
          throw Error(where + " must be 3 finite numbers");
        const double value = triple[c].get<double>();
        if (std::string(key) == "mean") {
          mean[3 * k + c] = value;
        } else {
          if (!(value > 0)) throw Error(where + " must be positive");
          variances[3 * k + c] = value * value;
        }
      }
    }
  }
  return GaussianPosePrior::fromVariances(mean, variances);
}

}  // namespace humanfit
