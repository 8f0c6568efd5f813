// `humanfit normals`: estimate and orient the normals of a scan, with a confidence per point.
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "humanfit/core/error.h"
#include "humanfit/core/mesh_io.h"
#include "humanfit/fitting/normal_estimation.h"
#include "humanfit/fitting/normal_orientation.h"
#include "progress_printer.h"
#include "scan_file.h"

namespace humanfit::cli {
namespace {

// Inputs at least this large get a progress line.
constexpr int kProgressMinimumPoints = 100000;

struct NormalsArguments {
  std::string input;
  std::string output;
  int k = NormalEstimationOptions().k;
  double radius = 0.0;
  std::string method = "robust";
  std::string loss = "cauchy";
  double sigma_noise = 0.0;
  std::vector<std::string> orient = {"mst"};
  bool denoise = false;
  int consensus_passes = 0;
  int threads = 0;
};

Eigen::Vector3d parseViewpoint(const std::string& text) {
  std::stringstream stream(text);
  Eigen::Vector3d viewpoint;
  char comma1 = 0, comma2 = 0;
  if (!(stream >> viewpoint[0] >> comma1 >> viewpoint[1] >> comma2 >> viewpoint[2]) || comma1 != ',' || comma2 != ',' ||
      !(stream >> std::ws).eof() || !viewpoint.allFinite()) {
    throw Error("--orient viewpoint: expected X,Y,Z (three numbers in metres), got '" + text + "'");
  }
  return viewpoint;
}

NormalOrientationOptions orientationOptions(const std::vector<std::string>& orient, const PointCloud& cloud) {
  NormalOrientationOptions options;
  const std::string& how = orient.at(0);
  if (how == "mst") {
    options.method = OrientationMethod::MinimumSpanningTree;
  } else if (how == "viewpoint") {
    if (orient.size() != 2) throw Error("--orient viewpoint needs the viewpoint: --orient viewpoint X,Y,Z");
    options.method = OrientationMethod::Viewpoint;
    options.viewpoint = parseViewpoint(orient[1]);
  } else if (how == "keep") {
    if (!cloud.hasNormals()) throw Error("--orient keep: the input has no normals whose orientation could be kept");
    options.method = OrientationMethod::Keep;
    options.reference_normals = cloud.normals;
  } else {
    throw Error("--orient: unknown method '" + how + "'; valid: mst, viewpoint X,Y,Z, keep");
  }
  if (how != "viewpoint" && orient.size() > 1)
    throw Error("--orient " + how + " takes no value, got '" + orient[1] + "'");
  return options;
}

void estimateScanNormals(const NormalsArguments& arguments) {
  Triangles faces;
  PointCloud cloud = readScanFile(arguments.input, faces);
  if (cloud.numPoints() == 0) throw Error(arguments.input + ": no points");
  NormalEstimationOptions options;
  options.method = parseNormalMethod(arguments.method);
  options.k = arguments.k;
  options.radius = arguments.radius;
  options.loss = parseLossType(arguments.loss);
  options.noise_scale = arguments.sigma_noise;
  options.denoise = arguments.denoise;
  options.consensus_passes = arguments.consensus_passes;
  options.num_threads = arguments.threads;
  NormalOrientationOptions orientation = orientationOptions(arguments.orient, cloud);
  if (orientation.method == OrientationMethod::MinimumSpanningTree && faces.rows() > 0) {
    // A mesh's own edges join only what its surface joins, where the nearest neighbours
    // would also join parts that touch (lips, toes, fingers).
    orientation.faces = std::move(faces);
  }
  NormalEstimationResult result;
  {
    ProgressPrinter progress;
    result = estimateNormals(cloud.points, options,
                             cloud.numPoints() >= kProgressMinimumPoints ? progress.callback() : ProgressCallback());
  }
  const NormalOrientationSummary oriented = orientNormals(cloud.points, result.normals, orientation);
  PointCloud output;
  output.points = options.denoise ? result.denoised : cloud.points;
  output.normals = result.normals;
  output.colors = cloud.colors;
  output.scalars = cloud.scalars;
  output.scalars["confidence"] = result.confidence;
  output.scalars["inlier"] = result.inlier.cast<double>().matrix();
  writePointCloud(output, arguments.output);
  std::cout << result.summary.oneLine() << "\n"
            << oriented.oneLine() << "\nwrote " << arguments.output << " (" << output.numPoints()
            << " points with normals, confidence and inlier flag)\n";
}

}  // namespace

void addNormalsCommand(CLI::App& app) {
  auto arguments = std::make_shared<NormalsArguments>();
  CLI::App* normals = app.add_subcommand(
      "normals",
      "Estimate consistently oriented normals of a scan (a point cloud, or a mesh's vertices) and write them with "
      "a per-point confidence (planarity, 0..1) and inlier flag");
  normals->add_option("INPUT", arguments->input, std::string("Scan: ") + kReadFormats)
      ->required()
      ->check(CLI::ExistingFile);
  normals
      ->add_option("-o,--output", arguments->output,
                   "Output point cloud (.ply keeps the confidence and inlier scalars)")
      ->required();
  normals->add_option("--k", arguments->k, "Neighbours per point (the point itself included)")
      ->check(CLI::Range(3, 10000))
      ->capture_default_str();
  normals->add_option("--radius", arguments->radius, "Neighbourhood radius in metres instead of the k nearest")
      ->check(CLI::PositiveNumber);
  normals
      ->add_option("--method", arguments->method,
                   "pca (fast), robust (IRLS: outliers) or lms (LMS + forward search: sharp features)")
      ->capture_default_str();
  normals
      ->add_option("--loss", arguments->loss,
                   "Robust loss: least-squares, least-absolute, l1-l2, least-power, fair, huber, cauchy, "
                   "geman-mcclure, welsch, tukey")
      ->capture_default_str();
  normals
      ->add_option("--sigma-noise", arguments->sigma_noise,
                   "Noise standard deviation in metres (default: estimated per point, 1.4826 MAD)")
      ->check(CLI::PositiveNumber);
  normals
      ->add_option("--orient", arguments->orient,
                   "mst (propagate along a minimum spanning tree, outward: over the mesh's edges for a mesh "
                   "input, else the nearest neighbours), viewpoint X,Y,Z (face the viewpoint) or keep (the "
                   "input normals' signs)")
      ->expected(1, 2)
      ->capture_default_str();
  normals->add_flag("--denoise", arguments->denoise, "Write the points projected onto their local MLS quadrics");
  normals
      ->add_option("--consensus-passes", arguments->consensus_passes,
                   "Robust method: refit each point N more times without the neighbours the last pass put "
                   "beyond 1.5 noise scales of their own plane (2 for scans with many near-surface outliers)")
      ->check(CLI::Range(0, 10));
  normals->add_option("--threads", arguments->threads, "Threads (default: all cores)")->check(CLI::NonNegativeNumber);
  normals->callback([arguments] { estimateScanNormals(*arguments); });
}

}  // namespace humanfit::cli
