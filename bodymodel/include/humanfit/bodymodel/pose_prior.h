#pragma once
// Pose priors and joint limits for fitting (SMPLify-style regularisers).
//
// GaussianPosePrior: E(p) = (p - mu)^T Sigma^-1 (p - mu) over the 3#J axis-angle pose
// values, written as residuals r = L (p - mu) with L^T L = Sigma^-1, so a Ceres problem
// minimises |r|^2 = the Mahalanobis distance squared. The root (joint 0) carries no prior.
// The fitter's Ceres cost of it, with a weight w: r = sqrt(w) L (p - mu)
// (fitting/internal/prior_costs.h).
//
// JointLimits: per joint, the axis-angle vector expressed in a joint frame F_k (columns:
// anatomical axes; identity = the world-aligned rest frame) must lie in a box
// [lower, upper]; the soft-limit residual is the distance outside the box per component.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "humanfit/bodymodel/body_model.h"

namespace humanfit {

class GaussianPosePrior {
 public:
  GaussianPosePrior() = default;
  // mean: 3#J; variances: 3#J per-value variances (radians^2); a zero or negative variance
  // is refused. Root entries (first 3) are ignored.
  static GaussianPosePrior fromVariances(const Eigen::VectorXd& mean, const Eigen::VectorXd& variances);
  // mean: 3#J; covariance: 3#J by 3#J symmetric positive definite (checked).
  static GaussianPosePrior fromCovariance(const Eigen::VectorXd& mean, const Eigen::MatrixXd& covariance);

  int numPoseValues() const { return static_cast<int>(mean_.size()); }
  const Eigen::VectorXd& mean() const { return mean_; }
  // L: 3#J by 3#J, upper-triangular, zero rows and columns for the root.
  const Eigen::MatrixXd& squareRootInformation() const { return square_root_information_; }

  // (p - mu)^T Sigma^-1 (p - mu), root excluded.
  double mahalanobisSquared(const Eigen::VectorXd& pose) const;

  // residuals (3#J values) = L (pose - mean); templated for Jets.
  template <typename T>
  void residuals(const T* pose, T* out) const {
    const int n = numPoseValues();
    for (int r = 0; r < n; ++r) {
      T sum = T(0);
      for (int c = r; c < n; ++c) {
        const double l = square_root_information_(r, c);
        if (l != 0.0) sum += l * (pose[c] - mean_[c]);
      }
      out[r] = sum;
    }
  }

 private:
  Eigen::VectorXd mean_;
  Eigen::MatrixXd square_root_information_;
};

class JointLimits {
 public:
  // frames: #J rotation matrices (columns = the axes the limits are measured along);
  // lower, upper: 3#J bounds in radians along those axes (lower <= upper, checked).
  JointLimits(std::vector<Eigen::Matrix3d> frames, Eigen::VectorXd lower, Eigen::VectorXd upper);

  int numPoseValues() const { return static_cast<int>(lower_.size()); }
  const std::vector<Eigen::Matrix3d>& frames() const { return frames_; }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }

  // True if every joint's pose lies inside its box, to within `tolerance` radians. The
  // default absorbs rounding: a pose clamped to the box along the frame's axes and turned
  // back into pose coordinates (frame * clamped) can land an ulp or so outside, by an
  // amount that depends on the CPU's math library.
  bool contains(const Eigen::VectorXd& pose, double tolerance = 1e-12) const;

  // Joint `joint`'s axis-angle vector clamped into its box along the frame's axes:
  // F_k clamp(F_k^T p_k, lower_k, upper_k).
  Eigen::Vector3d clampJoint(const Eigen::Vector3d& rotation, int joint) const;
  // The whole pose (3#J values) with every joint clamped.
  Eigen::VectorXd clamp(const Eigen::VectorXd& pose) const;
  // How far joint `joint`'s vector lies outside its box: the largest distance outside
  // along any of the frame's axes, radians (0 inside).
  double excess(const Eigen::Vector3d& rotation, int joint) const;

  // residuals (3#J): for each joint and axis, how far F_k^T p_k lies outside [lower, upper]
  // (zero inside). Continuous, piecewise linear.
  template <typename T>
  void residuals(const T* pose, T* out) const {
    for (int k = 0; k < static_cast<int>(frames_.size()); ++k) {
      for (int a = 0; a < 3; ++a) {
        T along = T(0);
        for (int c = 0; c < 3; ++c) along += frames_[k](c, a) * pose[3 * k + c];
        const double lo = lower_[3 * k + a];
        const double hi = upper_[3 * k + a];
        out[3 * k + a] = along > T(hi) ? along - T(hi) : (along < T(lo) ? along - T(lo) : T(0));
      }
    }
  }

 private:
  std::vector<Eigen::Matrix3d> frames_;
  Eigen::VectorXd lower_;
  Eigen::VectorXd upper_;
};

// A diagonal Gaussian prior estimated from example poses (e.g. retargeted motion capture):
// per value, the sample mean and variance, each standard deviation raised to at least
// `minimum_standard_deviation` radians (values the examples never move, such as fingers in
// a walk, would otherwise get an arbitrarily stiff prior). The root carries no prior (mean
// 0, variance 1). poses: each 3#J values; at least two.
GaussianPosePrior estimatePosePrior(const std::vector<Eigen::VectorXd>& poses,
                                    double minimum_standard_deviation = 0.05);

// A diagonal prior as JSON: {"mean": {joint: [x, y, z]}, "standard_deviation": {joint: [x, y, z]}}
// over the non-root joints (radians). Writing throws if the prior is not diagonal; reading
// throws naming the file and key for an unknown joint, a missing joint, a non-positive or
// non-finite value.
void writePosePriorJson(const BodyModel& model, const GaussianPosePrior& prior, const std::string& path);
GaussianPosePrior readPosePriorJson(const BodyModel& model, const std::string& path);

// Hand-set, anatomically sensible defaults for the game_engine rig of the default model
// (joint names such as spine_01, calf_l, lowerarm_r, index_02_l), documented in
// pose_prior_defaults.cpp; joints of other names get a broad prior (standard deviation 1 rad)
// and no limits beyond +-pi.
GaussianPosePrior defaultPosePrior(const BodyModel& model);
JointLimits defaultJointLimits(const BodyModel& model);

}  // namespace humanfit
