// The fitter's default stages (fitter.h), built field by field.
#include "humanfit/fitting/fitter.h"

namespace humanfit {

std::vector<FitStageOptions> defaultFitStages() {
  FitStageOptions rigid;
  rigid.name = "rigid";
  rigid.iterations = 12;
  rigid.refresh_every = 3;
  rigid.max_points = 2000;

  FitStageOptions pose;
  pose.name = "pose";
  pose.fit_pose = true;
  pose.iterations = 20;
  pose.refresh_every = 5;
  pose.prior_scale = 30.0;
  pose.final_prior_scale = 30.0;
  pose.max_points = 5000;

  FitStageOptions pose_shape;
  pose_shape.name = "pose+shape";
  pose_shape.fit_pose = true;
  pose_shape.fit_shape = true;
  pose_shape.iterations = 90;
  pose_shape.refresh_every = 5;
  pose_shape.prior_scale = 10.0;
  pose_shape.final_prior_scale = 1.0;
  pose_shape.max_points = 10000;

  FitStageOptions fingers;
  fingers.name = "fingers";
  fingers.fit_pose = true;
  fingers.fit_shape = true;
  fingers.fit_fingers = true;
  fingers.iterations = 40;
  fingers.refresh_every = 5;
  fingers.max_points = 10000;

  return {rigid, pose, pose_shape, fingers};
}

}  // namespace humanfit
