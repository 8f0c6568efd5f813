#pragma once
// Reading poses and shapes given by users.
//
// Pose JSON: an object mapping joint names to axis-angle 3-vectors (radians, relative to
// the parent, SMPL convention), e.g. {"calf_l": [0.6, 0, 0], "upperarm_r": [0, 0, -0.4]}.
// Joints not named keep zero rotation.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/forward.h"

namespace humanfit {

// Returns 3#J pose values; throws humanfit::Error naming the file and the offending key
// (unknown joint, listing the known ones; a value that is not 3 finite numbers).
Eigen::VectorXd readPoseJson(const BodyModel& model, const std::string& path);

// Same, from JSON text; `source` names it in error messages.
Eigen::VectorXd parsePoseJson(const BodyModel& model, const std::string& text, const std::string& source);

// Body parameters as JSON, the layout of `humanfit fit`'s params.json and of a simulated
// scan's truth file: {"shape": [betas], "pose": {joint name: [x, y, z]} (a pose file),
// "translation": [x, y, z] (metres), "scale": s}.
nlohmann::json bodyParametersToJson(const BodyModel& model, const BodyParameters& parameters);

// The inverse; `source` names the file in error messages. Missing "translation" and
// "scale" mean none; the pose must name model joints only.
BodyParameters bodyParametersFromJson(const BodyModel& model, const nlohmann::json& json, const std::string& source);

// Parses comma-separated betas ("0.5,-1,0"); throws on a non-number or more values than
// the model's shape components.
Eigen::VectorXd parseShapeList(const BodyModel& model, const std::string& list);

}  // namespace humanfit
