#pragma once
// Builds the default body model from the CC0 MakeHuman assets (see
// ../shared/assets/makehuman/README.md and docs/ARCHITECTURE.md, "The body model"):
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

// Checks num_shape_components >= 1, population_size > num_shape_components and
// held_out_size >= 1; throws humanfit::Error naming the field. buildMakeHumanModel calls it.
void validateMakeHumanModelOptions(const MakeHumanModelOptions& options);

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
MakeHumanModel buildMakeHumanModel(const MakeHumanModelOptions& options, const ProgressCallback& progress = {});

// A body model of one MakeHuman rig on the base mesh, without shape space or pose blend
// shapes, for checking retargeting against a rig's own skinning (the CMU rig, cmu_mb):
//  - template: the base mesh's skin (vertices 0..13379 of 3dobjs/base.obj, metres, +Y up,
//    facing +Z), the default model's vertex order and faces; the base mesh itself, not the
//    default model's population-mean template;
//  - kinematic tree and skinning weights: the rig's (rigs/standard/rig.<rig_name>.json,
//    weights.<rig_name>.json), every bone, the rig's own root as joint 0 (game_engine's
//    `Root` too), depth first with children by name, so parents before children. Every skin
//    vertex must have a weight in the file (cmu_mb's and game_engine's do); one without is an
//    Error naming it;
//  - joint regressor: each bone head as its rig defines it on the base mesh (the mean of its
//    joint CUBE's vertices, or of its MEAN strategy's vertices). A head whose vertices are
//    all skin vertices is their average; joint cubes are helper geometry outside the
//    template, so such a head is written as the non-negative combination (weights summing
//    to one) of the nearest skin vertices (up to 1024) that comes closest to it: within
//    0.1 mm for a head inside the skin; a head outside it gets the nearest point of their
//    convex hull if that is within 1 cm (game_engine's Root, on the floor between the
//    feet: 3.6 mm from it), else an Error naming the bone;
//  - mirror map from mesh_metadata/hm08.mirror.
// Passes validateBodyModel. Throws humanfit::Error naming the file at fault.
BodyModel buildMakeHumanRigModel(const std::string& assets_directory, const std::string& rig_name);

// Writes the report as JSON (atomically).
void writeMakeHumanReport(const MakeHumanModelReport& report, const std::string& path);

// Reads a report written by writeMakeHumanReport (the build writes the default model's
// beside it, models/humanfit-default.report.json); throws humanfit::Error naming the file
// and the missing or malformed field.
MakeHumanModelReport readMakeHumanReport(const std::string& path);

}  // namespace humanfit
