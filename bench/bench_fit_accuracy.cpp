// The fitter's accuracy table: the scenarios of the fitter tests (tests/fitting/) over many
// random plausible bodies (randomPlausibleBody seeds 1..N, scanner seed = body seed, 2 mm
// noise), fitted from the rest pose (initial alignment included) on 2 threads:
//   uniform   4000 uniform surface samples, default FitOptions
//   outliers  the same scan plus 10% outliers, FitOptions::outliers; ratio_* compares each
//             body's error with its own "uniform" error (the test's bound is 1.5)
//   depth     four 160x120 depth views with 6 holes (error over the seen vertices)
//   partial   one 240x180 front view, FitOptions::partial, body facing the camera (error
//             over the seen vertices)
//   mocap     as uniform, but each body takes a retargeted motion-capture pose (MakeHuman's
//             15 poses and 5 frames of CMU's 131_03, cycled) with its random shape and heading
//   fingers   50,000 uniform surface samples of a body whose finger joints are posed at
//             random (N(0, 0.2 rad) per axis-angle value, clamped into the joint limits)
//   fingers_noisy  the same bodies, 50,000 samples with 6 mm noise (three times a scanner's:
//             fitting the fingers must not make the hands worse there)
// Error = mean distance between fitted and true vertices (joints: posed joints); hand_mm is
// the mean over the hand vertices (largest skinning weight on a hand, finger or thumb
// joint: a quarter of the default model's), body_mm over the others.
//
// Run: bench_fit_accuracy [--benchmark_filter=scenario:2] (0 uniform, 1 outliers, 2 depth,
// 3 partial, 4 mocap, 5 fingers, 6 fingers_noisy); HUMANFIT_BENCH_BODIES=N (default 20);
// HUMANFIT_BENCH_VERBOSE=1 prints each body's errors; HUMANFIT_BENCH_POSE_PRIOR=FILE.json fits
// with that pose prior (humanfit model pose-prior) instead of the hand-set default. Counters: mean_mm and worst_mm
// (over bodies, vertex error), joint_mean_mm, joint_worst_mm, s_per_fit; outliers also
// ratio_mean and ratio_worst.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "bench_support.h"
#include <Eigen/Geometry>

#include "humanfit/bodymodel/rotation.h"
#include "humanfit/core/error.h"
#include "humanfit/fitting/fitter.h"
#include "humanfit/fitting/pose_corpus.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"

namespace humanfit {
namespace {

enum Scenario {
  kUniform = 0,
  kOutliers = 1,
  kDepth = 2,
  kPartial = 3,
  kMotionCapture = 4,
  kFingers = 5,
  kFingersNoisy = 6
};
const char* const kScenarioNames[] = {"uniform", "outliers", "depth", "partial", "mocap", "fingers", "fingers_noisy"};

// The mocap scenario's poses: MakeHuman's 15 and 5 frames of CMU take 131_03 (the hop),
// retargeted (capturedPoses); kept apart from 131_01 and 131_02 (walks), from which a prior
// can be estimated without seeing them.
const std::vector<CorpusPose>& motionCapturePoses() {
  static const std::vector<CorpusPose> poses = [] {
    const std::string assets = HUMANFIT_BENCH_ASSETS;
    std::vector<CorpusPose> all =
        capturedPoses(bench::defaultModel(), assets + "/poses/bvh", assets + "/../mocap/cmu", 5, 1);
    std::vector<CorpusPose> kept;
    for (const CorpusPose& pose : all) {
      if (pose.family == "makehuman" || pose.name.rfind("cmu/131_03", 0) == 0) kept.push_back(pose);
    }
    return kept;
  }();
  return poses;
}

int bodyCount() {
  const char* value = std::getenv("HUMANFIT_BENCH_BODIES");
  return value ? std::max(1, std::atoi(value)) : 20;
}

// HUMANFIT_BENCH_POSE_PRIOR=FILE.json: the fits use that prior (humanfit model pose-prior)
// instead of the hand-set default.
std::shared_ptr<const GaussianPosePrior> posePriorFromEnvironment() {
  static const std::shared_ptr<const GaussianPosePrior> prior = []() -> std::shared_ptr<const GaussianPosePrior> {
    const char* path = std::getenv("HUMANFIT_BENCH_POSE_PRIOR");
    if (!path) return nullptr;
    return std::make_shared<GaussianPosePrior>(readPosePriorJson(bench::defaultModel(), path));
  }();
  return prior;
}

struct Trial {
  VirtualScanOptions scan;
  FitOptions fit;
  RandomBodyOptions body;
};

Trial trialOf(int scenario, int seed) {
  Trial trial;
  trial.scan.noise_mm = 2.0;
  trial.scan.seed = static_cast<uint64_t>(seed);
  trial.scan.num_points = 4000;
  trial.fit.num_threads = 2;
  trial.fit.pose_prior = posePriorFromEnvironment();
  if (scenario == kOutliers) {
    trial.scan.outlier_fraction = 0.1;
    trial.fit.outliers = true;
  } else if (scenario == kDepth) {
    trial.scan.mode = ScanMode::DepthViews;
    trial.scan.num_views = 4;
    trial.scan.num_holes = 6;
    trial.scan.image_width = 160;
    trial.scan.image_height = 120;
  } else if (scenario == kPartial) {
    trial.scan.mode = ScanMode::DepthViews;
    trial.scan.partial = true;
    trial.scan.image_width = 240;
    trial.scan.image_height = 180;
    trial.fit.partial = true;
    trial.body.random_heading = false;  // view 0 looks at the front
  } else if (scenario == kFingers || scenario == kFingersNoisy) {
    trial.scan.num_points = 50000;
    if (scenario == kFingersNoisy) trial.scan.noise_mm = 6.0;
    trial.body.finger_standard_deviation = 0.2;
  }
  return trial;
}

struct Errors {
  double vertex = 0, joint = 0, seconds = 0;  // metres, metres, wall seconds of the fit
  double hand = 0, body = 0;                  // metres: mean over the hand vertices, the others
  std::string stage_details;                  // the stages' details (the fingers stage's hands)
};

Errors fitOnce(int scenario, int seed) {
  const BodyModel& model = bench::defaultModel();
  const Trial trial = trialOf(scenario, seed);
  BodyParameters truth = randomPlausibleBody(model, static_cast<uint64_t>(seed), trial.body);
  if (scenario == kMotionCapture) {
    // The random body's shape and heading, a captured pose.
    const std::vector<CorpusPose>& poses = motionCapturePoses();
    if (poses.empty()) throw Error("bench_fit_accuracy: no motion capture under " HUMANFIT_BENCH_ASSETS);
    const Eigen::Vector3d heading = truth.pose.head<3>();
    truth.pose = poses[(seed - 1) % poses.size()].pose;
    const Eigen::Matrix3d root = axisAngleToRotation(heading.data()) * axisAngleToRotation(truth.pose.data());
    const Eigen::AngleAxisd turned(root);
    truth.pose.head<3>() = turned.angle() * turned.axis();
  }
  const VirtualScan scan = virtualScanOfBody(model, truth, trial.scan);
  FitInput input;
  input.points = scan.cloud.points;
  const FitResult fit = Fitter(model, trial.fit).fit(input);
  const BodyState<double> expected = evaluateBody(model, truth);
  const Eigen::VectorXd distances = (fit.mesh.vertices - expected.vertices).rowwise().norm();
  Errors errors;
  if (scenario == kDepth || scenario == kPartial) {
    const std::vector<int> seen = scan.seenSurfaceVertices();
    for (int v : seen) errors.vertex += distances[v];
    errors.vertex /= static_cast<double>(std::max<std::size_t>(1, seen.size()));
  } else {
    errors.vertex = distances.mean();
  }
  static const std::vector<bool> hand = handVertices(model);
  int hand_count = 0;
  for (Eigen::Index v = 0; v < distances.size(); ++v) {
    (hand[v] ? errors.hand : errors.body) += distances[v];
    hand_count += hand[v] ? 1 : 0;
  }
  errors.hand /= std::max(1, hand_count);
  errors.body /= std::max<Eigen::Index>(1, distances.size() - hand_count);
  errors.joint = (evaluateBody(model, fit.parameters).posed_joints - expected.posed_joints).rowwise().norm().mean();
  for (const FitStageReport& stage : fit.stages) {
    errors.seconds += stage.seconds;
    if (!stage.detail.empty()) errors.stage_details += " [" + stage.name + ": " + stage.detail + "]";
  }
  errors.seconds += fit.alignment_seconds;
  return errors;
}

void benchmarkFitAccuracy(benchmark::State& state) {
  const int scenario = static_cast<int>(state.range(0));
  const int bodies = bodyCount();
  const bool verbose = std::getenv("HUMANFIT_BENCH_VERBOSE") != nullptr;
  for (auto _ : state) {
    double vertex_sum = 0, vertex_worst = 0, joint_sum = 0, joint_worst = 0, seconds = 0, hand_sum = 0, body_sum = 0;
    double ratio_sum = 0, ratio_worst = 0;
    for (int seed = 1; seed <= bodies; ++seed) {
      const Errors errors = fitOnce(scenario, seed);
      vertex_sum += errors.vertex;
      vertex_worst = std::max(vertex_worst, errors.vertex);
      joint_sum += errors.joint;
      hand_sum += errors.hand;
      body_sum += errors.body;
      joint_worst = std::max(joint_worst, errors.joint);
      seconds += errors.seconds;
      double ratio = 0;
      if (scenario == kOutliers) {
        ratio = errors.vertex / fitOnce(kUniform, seed).vertex;
        ratio_sum += ratio;
        ratio_worst = std::max(ratio_worst, ratio);
      }
      if (verbose) {
        std::fprintf(stderr, "%s seed %d: vertex %.2f mm, joint %.2f mm, hand %.2f mm, body %.2f mm, %.1f s%s%s\n",
                     kScenarioNames[scenario], seed, 1000 * errors.vertex, 1000 * errors.joint, 1000 * errors.hand,
                     1000 * errors.body, errors.seconds, errors.stage_details.c_str(),
                     scenario == kOutliers ? (", ratio " + std::to_string(ratio)).c_str() : "");
      }
    }
    state.counters["mean_mm"] = 1000 * vertex_sum / bodies;
    state.counters["worst_mm"] = 1000 * vertex_worst;
    state.counters["joint_mean_mm"] = 1000 * joint_sum / bodies;
    state.counters["joint_worst_mm"] = 1000 * joint_worst;
    state.counters["hand_mm"] = 1000 * hand_sum / bodies;
    state.counters["body_mm"] = 1000 * body_sum / bodies;
    state.counters["s_per_fit"] = seconds / bodies;
    if (scenario == kOutliers) {
      state.counters["ratio_mean"] = ratio_sum / bodies;
      state.counters["ratio_worst"] = ratio_worst;
    }
  }
  state.SetLabel(std::string(kScenarioNames[scenario]) + ", " + std::to_string(bodies) + " bodies");
}

BENCHMARK(benchmarkFitAccuracy)
    ->ArgName("scenario")
    ->DenseRange(kUniform, kFingersNoisy)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace
}  // namespace humanfit

BENCHMARK_MAIN();
