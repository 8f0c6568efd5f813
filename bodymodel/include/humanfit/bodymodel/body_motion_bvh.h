#pragma once
// A body model's motion as a BVH file, readable by motion-capture tools and by humanfit's
// retargeting (a round trip onto the same model: builtinSkeletonMap finds the model's own
// joint names).
//
// Skeleton: one BVH joint per model joint, same names and hierarchy, OFFSETs from the rest
// joints of the first frame's shape (metres, humanfit's axes: +Y up, facing +Z), an End
// Site on every leaf 5 cm along its parent's direction. Channels: the root has
// "Xposition Yposition Zposition Zrotation Yrotation Xrotation", every other joint
// "Zrotation Yrotation Xrotation", so each local rotation R_k(p_k) = Rz Ry Rx (degrees).
// The root's position channels hold the posed root joint minus its OFFSET (bvh.h adds the
// two), so the BVH's joints are the model's posed joints. Scale must be 1.

#include <vector>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/bvh.h"
#include "humanfit/bodymodel/forward.h"

namespace humanfit {

// frames: at least one; all with the first frame's shape and scale 1 (checked: a BVH
// skeleton cannot change its bone lengths). frame_time: seconds, > 0.
BvhMotion bodyMotionToBvh(const BodyModel& model, const std::vector<BodyParameters>& frames,
                          double frame_time = 1.0 / 30.0);

}  // namespace humanfit
