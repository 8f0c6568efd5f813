#pragma once
// Builds the default body model from the CC0 MakeHuman assets (see
// ../shared/assets/makehuman/README.md and DESIGN.md, "The body model"):
//  - template: the body surface of the base mesh hm08 (vertices 0..13379, vertex order
//    kept, quads split into triangles), decimetres -> metres, +Y up, facing +Z;
//  - kinematic tree and skinning weights: the game_engine rig without its Root bone
//    (pelvis becomes joint 0; Root's weights, if any, go to pelvis): 52 joints;
//  - shape space: PCA of a population of bodies sampled from the macro targets and the
//    body's local targets, each direction scaled by its standard deviation;
//  - joint regressor: sparse, non-negative, rows summing to one, fitted on that
//    population so that R V_s reproduces the rig's joint positions;
//  - mirror map from hm08.mirror; no pose blend shapes.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/core/progress.h"

namespace humanfit {

struct MakeHumanModelOptions {
  // Folder holding 3dobjs/, rigs/, targets/, mesh_metadata/.
  std::string assets_directory;
  // Number of PCA shape components kept (at least 16 is sensible).
  int num_shape_components = 20;
  // Bodies sampled for the PCA and the regressor fit (at least 1000 recommended).
  int population_size = 1500;
  // Further bodies, not used for fitting, on which the regressor error is reported.
  int held_out_size = 200;
  // Sampled ages: false keeps adults (18 to 90 years); true also samples children.
  bool include_children = false;
  // Seed of the population sampler; the same seed gives the same model.
  unsigned seed = 1;
};

// How well the regressor reproduces one joint on the held-out bodies (metres).
struct JointRegressorError {
  std::string joint_name;
  double mean_error = 0;
  double max_error = 0;
  // How the rig position of this joint is defined: "joint cube" (mean of the rig's joint
  // cube vertices) or "skin ring" (centre of the skin vertices shared by the weights of
  // the joint's bone and its parent's, used where the cube is not a stable function of
  // the skin, e.g. the knees).
  std::string target_definition;
};

struct MakeHumanModelReport {
  int population_size = 0;
  int held_out_size = 0;
  // Fraction of the population's shape variance explained by each kept component.
  Eigen::VectorXd explained_variance;
  // Standard deviation of each kept component (norm of its shape direction), metres.
  Eigen::VectorXd component_standard_deviations;
  std::vector<JointRegressorError> joint_errors;
  double mean_joint_error = 0;  // over all joints, held-out bodies, metres
  double max_joint_error = 0;
  // Human-readable multi-line summary (what the CLI prints).
  std::string summary() const;
};

struct MakeHumanModel {
  BodyModel model;
  MakeHumanModelReport report;
};

// Throws humanfit::Error naming the missing or malformed asset file.
MakeHumanModel buildMakeHumanModel(const MakeHumanModelOptions& options,
                                   const ProgressCallback& progress = {});

// Writes the report as JSON (atomically).
void writeMakeHumanReport(const MakeHumanModelReport& report, const std::string& path);

// Reads a report written by writeMakeHumanReport (the build writes the default model's
// beside it, models/humanfit-default.report.json); throws humanfit::Error naming the file
// and the missing or malformed field.
MakeHumanModelReport readMakeHumanReport(const std::string& path);

}  // namespace humanfit
