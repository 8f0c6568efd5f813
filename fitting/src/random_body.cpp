#include "humanfit/fitting/random_body.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "humanfit/bodymodel/pose_prior.h"
#include "humanfit/core/error.h"

namespace humanfit {
BodyParameters randomPlausibleBody(const BodyModel& model, uint64_t seed, const RandomBodyOptions& options) {
  validateRandomBodyOptions(options);
  std::mt19937_64 random(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  BodyParameters parameters = BodyParameters::restPose(model);

  const int num_shape = std::min(options.num_shape, model.numShapeComponents());
  parameters.shape = Eigen::VectorXd::Zero(model.numShapeComponents());
  for (int k = 0; k < num_shape; ++k) {
    parameters.shape[k] =
        std::clamp(options.shape_standard_deviation * normal(random), -options.shape_clip, options.shape_clip);
  }

  // The prior's square-root information is diag(1 / sigma) for a prior built from variances
  // (defaultPosePrior is), zero for the root.
  const GaussianPosePrior prior = defaultPosePrior(model);
  const JointLimits limits = defaultJointLimits(model);
  const Eigen::MatrixXd& information = prior.squareRootInformation();
  for (int k = 1; k < model.numJoints(); ++k) {
    Eigen::Vector3d rotation;
    for (int c = 0; c < 3; ++c) {
      const double l = information(3 * k + c, 3 * k + c);
      rotation[c] = prior.mean()[3 * k + c] + (l > 0.0 ? options.pose_scale / l : 0.0) * normal(random);
    }
    parameters.pose.segment<3>(3 * k) = limits.clampJoint(rotation, k);
  }
  if (options.random_heading) {
    std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI);
    parameters.pose.segment<3>(0) = Eigen::Vector3d(0.0, angle(random), 0.0);
  }
  if (options.finger_standard_deviation > 0.0) {
    // A generator of its own: the rest of the body is the same as without.
    std::mt19937_64 finger_random(seed ^ 0x9e3779b97f4a7c15ull);
    std::normal_distribution<double> finger_normal(0.0, options.finger_standard_deviation);
    for (int k = 1; k < model.numJoints(); ++k) {
      if (!isFingerJoint(model.joint_names[k])) continue;
      const Eigen::Vector3d rotation(finger_normal(finger_random), finger_normal(finger_random),
                                     finger_normal(finger_random));
      parameters.pose.segment<3>(3 * k) = limits.clampJoint(rotation, k);
    }
  }
  return parameters;
}

}  // namespace humanfit
