// `humanfit model info|pose|retarget|build-makehuman`: inspect, pose, retarget motion onto
// and build body models.
#include <iomanip>
#include <iostream>
#include <memory>

#include "bvh_body.h"
#include "commands.h"
#include "humanfit/bodymodel/bvh.h"
#include "humanfit/core/atomic_file.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/makehuman_model.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/bodymodel/pose_io.h"
#include "humanfit/bodymodel/pose_prior.h"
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
  BvhBodyArguments bvh;
};

void writePosedBody(const PoseArguments& arguments) {
  const std::string path = modelPathOrDefault(arguments.model_path);
  const BodyModel model = loadBodyModel(path);
  BodyParameters parameters = BodyParameters::restPose(model);
  if (!arguments.bvh.bvh.empty()) parameters = bodyFromBvh(model, arguments.bvh, std::cout);
  if (!arguments.shape.empty()) parameters.shape = parseShapeList(model, arguments.shape);
  if (!arguments.pose_file.empty()) parameters.pose = readPoseJson(model, arguments.pose_file);
  if (!arguments.translation.empty()) {
    parameters.translation =
        Eigen::Vector3d(arguments.translation[0], arguments.translation[1], arguments.translation[2]);
  }
  parameters.scale = arguments.scale;
  ForwardOptions options;
  options.use_pose_blend_shapes = !arguments.no_pose_blend_shapes;
  writeMesh(posedMesh(model, parameters, options), arguments.output);
  std::cout << "wrote " << arguments.output << " (" << model.numVertices() << " vertices, " << model.numFaces()
            << " faces)\n";
}

struct RetargetArguments {
  std::string bvh;
  std::string model_path;
  std::string joint_map;
  std::string output;
  int every = 1;
};

// One line per retargeted frame: the params.json layout plus "frame", "time" (seconds),
// "mean_joint_error_mm", "max_joint_error_mm" and "clamped" (joint: radians over the limit).
void retargetMotion(const RetargetArguments& arguments) {
  const BodyModel model = loadBodyModel(modelPathOrDefault(arguments.model_path));
  const BvhMotion motion = readBvh(arguments.bvh);
  if (motion.numFrames() == 0) throw Error(arguments.bvh + ": has no frames");
  const BvhRetargeter retargeter(model, motion, skeletonMapFor(model, motion, arguments.bvh, arguments.joint_map));
  double total = 0, worst = 0;
  int frames = 0, clamped_frames = 0;
  writeFileAtomically(arguments.output, [&](std::ostream& out) {
    for (int f = 0; f < motion.numFrames(); f += arguments.every) {
      const RetargetedFrame frame = retargeter.retarget(f);
      nlohmann::json line = bodyParametersToJson(model, frame.parameters);
      line["frame"] = f;
      line["time"] = f * motion.frame_time;
      line["mean_joint_error_mm"] = 1000.0 * frame.meanJointError();
      line["max_joint_error_mm"] = 1000.0 * frame.maxJointError();
      nlohmann::json clamped = nlohmann::json::object();
      for (const auto& [joint, excess] : frame.clamped_joints) clamped[joint] = excess;
      line["clamped"] = clamped;
      out << line.dump() << "\n";
      total += frame.meanJointError();
      worst = std::max(worst, frame.maxJointError());
      clamped_frames += frame.clamped_joints.empty() ? 0 : 1;
      ++frames;
    }
  });
  std::cout << "retargeted " << frames << " of " << motion.numFrames() << " frames with the " << retargeter.map().name
            << " map: joints to the BVH's mean " << std::fixed << std::setprecision(1) << 1000.0 * total / frames
            << " mm, largest " << 1000.0 * worst << " mm; " << clamped_frames
            << " frames bent past the joint limits (clamped)\n"
            << "wrote " << arguments.output << "\n";
}

struct PosePriorArguments {
  std::vector<std::string> bvh_files;
  std::string model_path;
  std::string joint_map;
  std::string output;
  int every = 1;
  double minimum_standard_deviation = 0.05;
};

// A diagonal Gaussian pose prior from the retargeted frames of BVH files.
void estimatePosePriorFromBvh(const PosePriorArguments& arguments) {
  const BodyModel model = loadBodyModel(modelPathOrDefault(arguments.model_path));
  std::vector<Eigen::VectorXd> poses;
  for (const std::string& path : arguments.bvh_files) {
    const BvhMotion motion = readBvh(path);
    const BvhRetargeter retargeter(model, motion, skeletonMapFor(model, motion, path, arguments.joint_map));
    for (int f = 0; f < motion.numFrames(); f += arguments.every)
      poses.push_back(retargeter.retarget(f).parameters.pose);
  }
  const GaussianPosePrior prior = estimatePosePrior(poses, arguments.minimum_standard_deviation);
  writePosePriorJson(model, prior, arguments.output);
  // The estimated spread against the hand-set default's, over the non-root values.
  const GaussianPosePrior hand_set = defaultPosePrior(model);
  const Eigen::Index n = prior.numPoseValues() - 3;
  const Eigen::ArrayXd estimated = prior.squareRootInformation().diagonal().tail(n).array().inverse();
  const Eigen::ArrayXd default_spread = hand_set.squareRootInformation().diagonal().tail(n).array().inverse();
  std::cout << "estimated from " << poses.size() << " retargeted frames of " << arguments.bvh_files.size()
            << " file(s): standard deviation " << std::fixed << std::setprecision(3) << estimated.mean()
            << " rad on average (hand-set default " << default_spread.mean() << "), mean "
            << prior.mean().tail(n).cwiseAbs().mean() << " rad from rest on average\n"
            << "wrote " << arguments.output << " (use it with --pose-prior in fit and register)\n";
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
  CLI::App* model = app.add_subcommand("model", "Inspect, pose, retarget motion capture onto and build body models");
  model->require_subcommand(1);
  const std::string model_help =
      "Body model .npz (SMPL-family layout); default: the model the build made from the "
      "MakeHuman assets, or $HUMANFIT_MODEL";

  auto info_path = std::make_shared<std::string>();
  CLI::App* info =
      model->add_subcommand("info",
                            "Print a model's vertices, faces, joints (names, parents), shape components and "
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
  pose->add_option("--translation", pose_arguments->translation, "Global translation X Y Z in metres")->expected(3);
  pose->add_option("--scale", pose_arguments->scale, "Global scale (default 1)")->check(CLI::PositiveNumber);
  pose->add_flag("--no-pose-blend-shapes", pose_arguments->no_pose_blend_shapes,
                 "Do not apply the model's pose blend shapes");
  CLI::Option* bvh = addBvhBodyOptions(*pose, pose_arguments->bvh);
  bvh->excludes(pose->get_option("--pose"));
  pose->add_option("-o,--output", pose_arguments->output, "Output mesh (.ply, .obj or .off)")->required();
  pose->callback([pose_arguments] { writePosedBody(*pose_arguments); });

  auto retarget_arguments = std::make_shared<RetargetArguments>();
  CLI::App* retarget = model->add_subcommand(
      "retarget",
      "Retarget a BVH motion onto the model and write one body per line (JSON Lines, the params.json layout "
      "plus frame, time, joint errors to the BVH's skeleton in mm, and the joints clamped to the limits)");
  retarget->add_option("BVH", retarget_arguments->bvh, "BVH motion-capture file")->required()->check(CLI::ExistingFile);
  retarget->add_option("--model", retarget_arguments->model_path, model_help);
  retarget
      ->add_option("--joint-map", retarget_arguments->joint_map,
                   "JSON skeleton map for skeletons other than MakeHuman's default, CMU's and the model's own")
      ->check(CLI::ExistingFile);
  retarget->add_option("--every", retarget_arguments->every, "Keep every K-th frame, from frame 0")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  retarget->add_option("-o,--output", retarget_arguments->output, "Output poses (.jsonl)")->required();
  retarget->callback([retarget_arguments] { retargetMotion(*retarget_arguments); });

  auto prior_arguments = std::make_shared<PosePriorArguments>();
  CLI::App* prior = model->add_subcommand(
      "pose-prior",
      "Estimate a diagonal Gaussian pose prior from BVH motion capture retargeted onto the model (per pose "
      "value: mean and standard deviation over the frames), for fit and register --pose-prior");
  prior->add_option("BVH", prior_arguments->bvh_files, "BVH files")->required()->check(CLI::ExistingFile);
  prior->add_option("--model", prior_arguments->model_path, model_help);
  prior->add_option("--joint-map", prior_arguments->joint_map, "JSON skeleton map (see model retarget)")
      ->check(CLI::ExistingFile);
  prior->add_option("--every", prior_arguments->every, "Use every K-th frame")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  prior
      ->add_option("--min-std", prior_arguments->minimum_standard_deviation,
                   "Smallest standard deviation (radians), for values the frames hardly move")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  prior->add_option("-o,--output", prior_arguments->output, "Output prior (.json)")->required();
  prior->callback([prior_arguments] { estimatePosePriorFromBvh(*prior_arguments); });

  auto build_arguments = std::make_shared<BuildArguments>();
  CLI::App* build =
      model->add_subcommand("build-makehuman",
                            "Build a body model from the CC0 MakeHuman assets: template, game_engine rig and weights, "
                            "PCA shape space of sampled bodies, fitted joint regressor");
  build->add_option("--assets", build_arguments->assets, "MakeHuman asset folder (holding 3dobjs/, rigs/, targets/)")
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
