// `humanfit model info|pose|build-makehuman`: inspect, pose and build body models.
#include <iomanip>
#include <iostream>
#include <memory>

#include "commands.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/makehuman_model.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/pose_io.h"
#include "humanfit/core/error.h"
#include "humanfit/core/mesh_io.h"
#include "progress_printer.h"

namespace humanfit::cli {
namespace {

void printModelInfo(const std::string& path) {
  const BodyModel model = loadBodyModel(path);
  std::cout << "model: " << path << "\n"
            << "vertices: " << model.numVertices() << "\n"
            << "faces: " << model.numFaces() << "\n"
            << "joints: " << model.numJoints() << "\n"
            << "shape components: " << model.numShapeComponents() << "\n"
            << "pose blend shapes: " << (model.hasPoseBlendShapes() ? "yes" : "no") << "\n"
            << "mirror map: " << (model.mirror.empty() ? "no" : "yes") << "\n";
  if (model.shape_explained_variance.size() > 0) {
    std::cout << "explained variance (cumulative):";
    double total = 0;
    for (Eigen::Index k = 0; k < model.shape_explained_variance.size(); ++k) {
      total += model.shape_explained_variance[k];
      std::cout << (k % 10 == 0 ? "\n  " : " ") << std::fixed << std::setprecision(3) << total;
    }
    std::cout << "\n";
  }
  std::cout << "joint  name  parent\n";
  for (int k = 0; k < model.numJoints(); ++k) {
    const int parent = model.parents[k];
    std::cout << std::setw(5) << k << "  " << model.joint_names[k] << "  "
              << (parent < 0 ? std::string("-") : model.joint_names[parent]) << "\n";
  }
}

struct PoseArguments {
  std::string model_path;
  std::string shape;
  std::string pose_file;
  std::string output;
  std::vector<double> translation;
  double scale = 1.0;
  bool no_pose_blend_shapes = false;
};

void writePosedBody(const PoseArguments& arguments) {
  const std::string path = modelPathOrDefault(arguments.model_path);
  const BodyModel model = loadBodyModel(path);
  BodyParameters parameters = BodyParameters::restPose(model);
  if (!arguments.shape.empty()) parameters.shape = parseShapeList(model, arguments.shape);
  if (!arguments.pose_file.empty()) parameters.pose = readPoseJson(model, arguments.pose_file);
  if (!arguments.translation.empty()) {
    parameters.translation = Eigen::Vector3d(arguments.translation[0], arguments.translation[1],
                                             arguments.translation[2]);
  }
  parameters.scale = arguments.scale;
  ForwardOptions options;
  options.use_pose_blend_shapes = !arguments.no_pose_blend_shapes;
  writeMesh(posedMesh(model, parameters, options), arguments.output);
  std::cout << "wrote " << arguments.output << " (" << model.numVertices() << " vertices, "
            << model.numFaces() << " faces)\n";
}

struct BuildArguments {
  std::string assets;
  std::string output;
  std::string report;
  int components = MakeHumanModelOptions().num_shape_components;
  int population = MakeHumanModelOptions().population_size;
  int held_out = MakeHumanModelOptions().held_out_size;
  unsigned seed = MakeHumanModelOptions().seed;
  bool children = false;
};

void buildMakeHuman(const BuildArguments& arguments) {
  MakeHumanModelOptions options;
  options.assets_directory = arguments.assets;
  options.num_shape_components = arguments.components;
  options.population_size = arguments.population;
  options.held_out_size = arguments.held_out;
  options.seed = arguments.seed;
  options.include_children = arguments.children;
  MakeHumanModel built;
  {
    ProgressPrinter progress;
    built = buildMakeHumanModel(options, progress.callback());
  }
  saveBodyModel(built.model, arguments.output);
  if (!arguments.report.empty()) writeMakeHumanReport(built.report, arguments.report);
  std::cout << built.report.summary() << "wrote " << arguments.output << "\n";
}

}  // namespace

void addModelCommand(CLI::App& app) {
  CLI::App* model = app.add_subcommand("model", "Inspect, pose and build body models");
  model->require_subcommand(1);
  const std::string model_help =
      "Body model .npz (SMPL-family layout); default: the model the build made from the "
      "MakeHuman assets, or $HUMANFIT_MODEL";

  auto info_path = std::make_shared<std::string>();
  CLI::App* info = model->add_subcommand(
      "info", "Print a model's vertices, faces, joints (names, parents), shape components and "
              "whether it has pose blend shapes; with no MODEL, names the default model's path");
  info->add_option("MODEL", *info_path, model_help);
  info->callback([info_path] { printModelInfo(modelPathOrDefault(*info_path)); });

  auto pose_arguments = std::make_shared<PoseArguments>();
  CLI::App* pose = model->add_subcommand("pose", "Write the body for a given shape and pose as a mesh");
  pose->add_option("MODEL", pose_arguments->model_path, model_help);
  pose->add_option("--shape", pose_arguments->shape,
                   "Comma-separated shape coefficients (betas, in standard deviations), e.g. 1.5,-0.5");
  pose->add_option("--pose", pose_arguments->pose_file,
                   "JSON file mapping joint names to axis-angle [x, y, z] (radians, relative to the "
                   "parent); joints not named stay at the rest pose")
      ->check(CLI::ExistingFile);
  pose->add_option("--translation", pose_arguments->translation, "Global translation X Y Z in metres")
      ->expected(3);
  pose->add_option("--scale", pose_arguments->scale, "Global scale (default 1)")->check(CLI::PositiveNumber);
  pose->add_flag("--no-pose-blend-shapes", pose_arguments->no_pose_blend_shapes,
                 "Do not apply the model's pose blend shapes");
  pose->add_option("-o,--output", pose_arguments->output, "Output mesh (.ply, .obj or .off)")->required();
  pose->callback([pose_arguments] { writePosedBody(*pose_arguments); });

  auto build_arguments = std::make_shared<BuildArguments>();
  CLI::App* build = model->add_subcommand(
      "build-makehuman",
      "Build a body model from the CC0 MakeHuman assets: template, game_engine rig and weights, "
      "PCA shape space of sampled bodies, fitted joint regressor");
  build->add_option("--assets", build_arguments->assets,
                    "MakeHuman asset folder (holding 3dobjs/, rigs/, targets/)")
      ->required()
      ->check(CLI::ExistingDirectory);
  build->add_option("-o,--output", build_arguments->output, "Output model (.npz)")->required();
  build->add_option("--components", build_arguments->components, "Shape components kept")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  build->add_option("--population", build_arguments->population, "Bodies sampled for the PCA and regressor")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  build->add_option("--held-out", build_arguments->held_out, "Further bodies on which errors are reported")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  build->add_option("--seed", build_arguments->seed, "Seed of the body sampler")->capture_default_str();
  build->add_flag("--children", build_arguments->children, "Also sample children (default: ages 18 to 90)");
  build->add_option("--report", build_arguments->report, "Also write the build report as JSON");
  build->callback([build_arguments] { buildMakeHuman(*build_arguments); });
}

}  // namespace humanfit::cli
