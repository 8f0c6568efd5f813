#include "humanfit/bodymodel/pose_prior.h"

#include <algorithm>

#include <Eigen/Cholesky>
#include <cmath>
#include <string>

#include "humanfit/core/error.h"

namespace humanfit {
namespace {

constexpr int kRootValues = 3;  // the root's rotation is free: no prior on it

void checkMean(const Eigen::VectorXd& mean) {
  if (mean.size() < kRootValues || mean.size() % 3 != 0 || !mean.allFinite()) {
    throw Error("pose prior: the mean must hold 3 finite values per joint, got " + std::to_string(mean.size()) +
                " values");
  }
}

}  // namespace

GaussianPosePrior GaussianPosePrior::fromVariances(const Eigen::VectorXd& mean, const Eigen::VectorXd& variances) {
  checkMean(mean);
  if (variances.size() != mean.size()) {
    throw Error("pose prior: " + std::to_string(variances.size()) + " variances for " + std::to_string(mean.size()) +
                " pose values");
  }
  GaussianPosePrior prior;
  prior.mean_ = mean;
  prior.square_root_information_ = Eigen::MatrixXd::Zero(mean.size(), mean.size());
  for (Eigen::Index i = kRootValues; i < mean.size(); ++i) {
    if (!(variances[i] > 0.0) || !std::isfinite(variances[i])) {
      throw Error("pose prior: variance of pose value " + std::to_string(i) + " (joint " + std::to_string(i / 3) +
                  ") must be positive and finite");
    }
    prior.square_root_information_(i, i) = 1.0 / std::sqrt(variances[i]);
  }
  return prior;
}

GaussianPosePrior GaussianPosePrior::fromCovariance(const Eigen::VectorXd& mean, const Eigen::MatrixXd& covariance) {
  checkMean(mean);
  const Eigen::Index n = mean.size();
  if (covariance.rows() != n || covariance.cols() != n) {
    throw Error("pose prior: covariance must be " + std::to_string(n) + " by " + std::to_string(n));
  }
  const Eigen::Index m = n - kRootValues;
  const Eigen::MatrixXd body = covariance.bottomRightCorner(m, m);
  if (!body.allFinite() ||
      (body - body.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + body.cwiseAbs().maxCoeff())) {
    throw Error("pose prior: covariance must be finite and symmetric");
  }
  Eigen::LLT<Eigen::MatrixXd> covariance_factor(body);
  if (covariance_factor.info() != Eigen::Success) {
    throw Error("pose prior: covariance is not positive definite");
  }
  const Eigen::MatrixXd information = covariance_factor.solve(Eigen::MatrixXd::Identity(m, m));
  Eigen::LLT<Eigen::MatrixXd> information_factor(0.5 * (information + information.transpose()));
  GaussianPosePrior prior;
  prior.mean_ = mean;
  prior.square_root_information_ = Eigen::MatrixXd::Zero(n, n);
  // information = L L^T with L lower-triangular, so U = L^T is upper-triangular with U^T U = information.
  prior.square_root_information_.bottomRightCorner(m, m) = information_factor.matrixU();
  return prior;
}

double GaussianPosePrior::mahalanobisSquared(const Eigen::VectorXd& pose) const {
  if (pose.size() != mean_.size()) {
    throw Error("pose prior: pose has " + std::to_string(pose.size()) + " values, expected " +
                std::to_string(mean_.size()));
  }
  return (square_root_information_ * (pose - mean_)).squaredNorm();
}

JointLimits::JointLimits(std::vector<Eigen::Matrix3d> frames, Eigen::VectorXd lower, Eigen::VectorXd upper)
    : frames_(std::move(frames)), lower_(std::move(lower)), upper_(std::move(upper)) {
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(frames_.size());
  if (lower_.size() != n || upper_.size() != n) {
    throw Error("joint limits: " + std::to_string(frames_.size()) + " joint frames need " + std::to_string(n) +
                " lower and upper bounds");
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(lower_[i] <= upper_[i])) {
      throw Error("joint limits: lower bound above upper bound for joint " + std::to_string(i / 3) + ", axis " +
                  std::to_string(i % 3));
    }
  }
  for (std::size_t k = 0; k < frames_.size(); ++k) {
    if ((frames_[k].transpose() * frames_[k] - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9) {
      throw Error("joint limits: frame of joint " + std::to_string(k) + " is not orthonormal");
    }
  }
}

bool JointLimits::contains(const Eigen::VectorXd& pose, double tolerance) const {
  if (pose.size() != numPoseValues()) {
    throw Error("joint limits: pose has " + std::to_string(pose.size()) + " values, expected " +
                std::to_string(numPoseValues()));
  }
  Eigen::VectorXd outside(pose.size());
  residuals(pose.data(), outside.data());
  return (outside.array().abs() <= tolerance).all();
}

Eigen::Vector3d JointLimits::clampJoint(const Eigen::Vector3d& rotation, int joint) const {
  const Eigen::Matrix3d& frame = frames_.at(joint);
  const Eigen::Vector3d along = frame.transpose() * rotation;
  return frame * along.cwiseMax(lower_.segment<3>(3 * joint)).cwiseMin(upper_.segment<3>(3 * joint));
}

Eigen::VectorXd JointLimits::clamp(const Eigen::VectorXd& pose) const {
  if (pose.size() != numPoseValues()) {
    throw Error("joint limits: pose has " + std::to_string(pose.size()) + " values, expected " +
                std::to_string(numPoseValues()));
  }
  Eigen::VectorXd clamped(pose.size());
  for (int k = 0; k < static_cast<int>(frames_.size()); ++k) {
    clamped.segment<3>(3 * k) = clampJoint(pose.segment<3>(3 * k), k);
  }
  return clamped;
}

double JointLimits::excess(const Eigen::Vector3d& rotation, int joint) const {
  const Eigen::Vector3d along = frames_.at(joint).transpose() * rotation;
  const Eigen::Vector3d below = lower_.segment<3>(3 * joint) - along;
  const Eigen::Vector3d above = along - upper_.segment<3>(3 * joint);
  return std::max(0.0, std::max(below.maxCoeff(), above.maxCoeff()));
}

}  // namespace humanfit
