// buildMakeHumanModel: reads the MakeHuman assets, samples the body population, and
// assembles the BodyModel from the template, shape space, skeleton and joint regressor.

#include "humanfit/bodymodel/makehuman_model.h"

#include "humanfit/core/error.h"
#include "makehuman_assets.h"
#include "makehuman_joint_regressor.h"
#include "makehuman_population.h"
#include "makehuman_shape_space.h"
#include "makehuman_skeleton.h"

namespace humanfit {

MakeHumanModel buildMakeHumanModel(const MakeHumanModelOptions& options, const ProgressCallback& progress) {
  using namespace makehuman;
  validateMakeHumanModelOptions(options);
  const std::string& assets = options.assets_directory;
  if (progress) progress("reading the MakeHuman assets", -1.0);
  MakeHumanShapeAssets shape_assets = readShapeAssets(assets);
  const int num_mesh_vertices = static_cast<int>(shape_assets.base_mesh.vertices.rows());
  const VertexGroups groups = readVertexGroups(assetPath(assets, "mesh_metadata/basemesh_vertex_groups.json"));
  const std::vector<RigBone> bones =
      readRig(assetPath(assets, "rigs/standard/rig.game_engine.json"), groups, num_mesh_vertices);
  const std::string weights_path = assetPath(assets, "rigs/standard/weights.game_engine.json");
  const Skeleton skeleton =
      buildSkeleton(bones, readSkinningWeights(weights_path, num_mesh_vertices), kBodyVertexCount, weights_path);
  std::vector<int> mirror = readMirror(assetPath(assets, "mesh_metadata/hm08.mirror"), kBodyVertexCount);

  // One stream of parameters: the first population_size bodies train, the rest are held out.
  const std::vector<BodyParameters> parameters =
      sampleBodyParameters(options.population_size + options.held_out_size, options.seed, options.include_children,
                           static_cast<int>(shape_assets.modifiers.size()));
  const std::vector<BodyParameters> training_parameters(parameters.begin(),
                                                        parameters.begin() + options.population_size);
  const std::vector<BodyParameters> held_out_parameters(parameters.begin() + options.population_size, parameters.end());
  const Population training = composeBodies(training_parameters, shape_assets, skeleton.head_vertices, progress);
  const Population held_out = composeBodies(held_out_parameters, shape_assets, skeleton.head_vertices, progress);

  if (progress) progress("computing the shape space", -1.0);
  const ShapeSpace shape_space = computeShapeSpace(training.body_vertices, options.num_shape_components);

  const JointRegressorFit regressor = fitJointRegressor(
      training.body_vertices, training.point_positions, held_out.body_vertices, held_out.point_positions,
      skeleton.skinning_weights, skeleton.parents, skeleton.joint_names, JointRegressorOptions{}, progress);

  MakeHumanModel built;
  BodyModel& model = built.model;
  // The template is the population mean, not MakeHuman's default body, so that zero shape
  // coefficients are the mean body and the unit Gaussian shape prior is centred (SMPL's
  // template is likewise its population's mean). Pose zero is the assets' A-pose.
  model.template_vertices = Eigen::Map<const Points>(shape_space.mean.data(), kBodyVertexCount, 3);
  model.faces = shape_assets.base_mesh.body_faces;
  model.shape_directions = shape_space.directions;
  model.pose_directions.resize(3 * kBodyVertexCount, 0);
  model.skinning_weights = skeleton.skinning_weights;
  model.joint_regressor = regressor.regressor;
  model.parents = skeleton.parents;
  model.joint_names = skeleton.joint_names;
  model.mirror = std::move(mirror);
  model.shape_standard_deviations = shape_space.standard_deviations;
  model.shape_explained_variance = shape_space.explained_variance;

  MakeHumanModelReport& report = built.report;
  report.population_size = options.population_size;
  report.held_out_size = options.held_out_size;
  report.explained_variance = shape_space.explained_variance;
  report.component_standard_deviations = shape_space.standard_deviations;
  report.joint_errors = regressor.errors;
  for (const JointRegressorError& error : report.joint_errors) {
    report.mean_joint_error += error.mean_error / static_cast<double>(report.joint_errors.size());
    report.max_joint_error = std::max(report.max_joint_error, error.max_error);
  }
  return built;
}

}  // namespace humanfit
