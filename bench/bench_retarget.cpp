// Retargeting accuracy and speed (bodymodel/retarget.h) on the motion capture of the
// assets the build read: MakeHuman's 15 single-frame poses and every HUMANFIT_BENCH_EVERY-th
// frame (default 10) of the three CMU takes, onto the default model with the built-in maps.
// Error = distance between each same-place model joint, posed, and its BVH joint.
//
// Prints one line per file: frames, mean over frames of the mean joint error, the worst
// frame's mean, the largest joint error, frames with a joint clamped to the limits (the
// BVH bent it further), frames whose posed body has one part inside another (the
// self-check's interpenetration test, registration/self_check.h, on the body itself: a
// hand inside the pelvis is a retargeting error, not a pose), and milliseconds per frame;
// then totals per skeleton. The timed
// loop (benchmark counters) retargets CMU frames one by one with a retargeter built once.
//
// benchmarkPosePriorStatistics prints the hand-set pose prior's spread beside the mean and
// spread of the retargeted frames, joint by joint.
//
// Run: bench_retarget [--benchmark_filter=...]; HUMANFIT_BENCH_EVERY=K.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "bench_support.h"
#include "humanfit/bodymodel/bvh.h"
#include "humanfit/bodymodel/pose_prior.h"
#include "humanfit/bodymodel/retarget.h"
#include "humanfit/registration/self_check.h"

namespace humanfit {
namespace {

const std::string kAssets = HUMANFIT_BENCH_ASSETS;

std::vector<std::string> bvhFiles(const std::string& folder) {
  std::vector<std::string> files;
  if (!std::filesystem::is_directory(folder)) return files;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.path().extension() == ".bvh") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// MakeHuman's poses, then the CMU takes.
std::vector<std::string> motionCaptureFiles() {
  std::vector<std::string> files = bvhFiles(kAssets + "/poses/bvh");
  for (const std::string& file : bvhFiles(kAssets + "/../mocap/cmu")) files.push_back(file);
  return files;
}

int every() {
  const char* value = std::getenv("HUMANFIT_BENCH_EVERY");
  return value ? std::max(1, std::atoi(value)) : 10;
}

struct Totals {
  int frames = 0;
  double sum_of_means = 0, worst_mean = 0, worst_joint = 0, seconds = 0;
  int clamped_frames = 0, penetrating_frames = 0;
};

// Whether the posed body has a part inside another, by the self-check's test.
bool selfPenetrating(const BodyModel& model, const BodyParameters& parameters) {
  const TriangleMesh body = posedMesh(model, parameters);
  return !checkRegistration(model, body, body, parameters).measures.penetrations.empty();
}

void printRow(const std::string& name, const Totals& t) {
  std::printf("%-22s %6d %9.2f %9.2f %9.2f %8d %11d %9.1f\n", name.c_str(), t.frames, 1000 * t.sum_of_means / t.frames,
              1000 * t.worst_mean, 1000 * t.worst_joint, t.clamped_frames, t.penetrating_frames,
              1000 * t.seconds / t.frames);
}

void benchmarkRetargetAccuracy(benchmark::State& state) {
  const BodyModel& model = bench::defaultModel();
  const std::vector<std::string> files = motionCaptureFiles();
  if (files.empty()) {
    state.SkipWithError(("no BVH files under " + kAssets).c_str());
    return;
  }
  for (auto _ : state) {
    std::printf("file                   frames   mean_mm  worst_mm  joint_mm  clamped penetrating  ms/frame\n");
    std::map<std::string, Totals> by_map;
    for (const std::string& file : files) {
      const BvhMotion motion = readBvh(file);
      const BvhRetargeter retargeter(model, motion, builtinSkeletonMap(model, motion, file));
      Totals totals;
      for (int f = 0; f < motion.numFrames(); f += every()) {
        const auto start = std::chrono::steady_clock::now();
        const RetargetedFrame frame = retargeter.retarget(f);
        totals.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        ++totals.frames;
        totals.sum_of_means += frame.meanJointError();
        totals.worst_mean = std::max(totals.worst_mean, frame.meanJointError());
        totals.worst_joint = std::max(totals.worst_joint, frame.maxJointError());
        totals.clamped_frames += frame.clamped_joints.empty() ? 0 : 1;
        totals.penetrating_frames += selfPenetrating(model, frame.parameters);
      }
      printRow(std::filesystem::path(file).filename().string(), totals);
      Totals& all = by_map[retargeter.map().name];
      all.frames += totals.frames;
      all.sum_of_means += totals.sum_of_means;
      all.worst_mean = std::max(all.worst_mean, totals.worst_mean);
      all.worst_joint = std::max(all.worst_joint, totals.worst_joint);
      all.clamped_frames += totals.clamped_frames;
      all.penetrating_frames += totals.penetrating_frames;
      all.seconds += totals.seconds;
    }
    for (const auto& [name, totals] : by_map) {
      printRow("total " + name, totals);
      state.counters[name + "_mean_mm"] = 1000 * totals.sum_of_means / totals.frames;
      state.counters[name + "_worst_mean_mm"] = 1000 * totals.worst_mean;
      state.counters[name + "_penetrating_frames"] = totals.penetrating_frames;
    }
  }
}
BENCHMARK(benchmarkRetargetAccuracy)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

void benchmarkRetargetFrame(benchmark::State& state) {
  const std::string path = kAssets + "/../mocap/cmu/131_03.bvh";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError(("no " + path).c_str());
    return;
  }
  const BodyModel& model = bench::defaultModel();
  const BvhMotion motion = readBvh(path);
  const BvhRetargeter retargeter(model, motion, builtinSkeletonMap(model, motion, path));
  int frame = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(retargeter.retarget(frame));
    frame = (frame + 37) % motion.numFrames();
  }
}
BENCHMARK(benchmarkRetargetFrame)->Unit(benchmark::kMillisecond);

// The hand-set pose prior (defaultPosePrior) against the statistics of the retargeted
// frames (estimatePosePrior of MakeHuman's poses and every HUMANFIT_BENCH_EVERY-th CMU
// frame): per joint, the three values' mean and standard deviation, radians.
void benchmarkPosePriorStatistics(benchmark::State& state) {
  const BodyModel& model = bench::defaultModel();
  const std::vector<std::string> files = motionCaptureFiles();
  if (files.empty()) {
    state.SkipWithError(("no BVH files under " + kAssets).c_str());
    return;
  }
  for (auto _ : state) {
    std::vector<Eigen::VectorXd> poses;
    for (const std::string& file : files) {
      const BvhMotion motion = readBvh(file);
      const BvhRetargeter retargeter(model, motion, builtinSkeletonMap(model, motion, file));
      for (int f = 0; f < motion.numFrames(); f += every()) poses.push_back(retargeter.retarget(f).parameters.pose);
    }
    const GaussianPosePrior corpus = estimatePosePrior(poses);
    const GaussianPosePrior hand_set = defaultPosePrior(model);
    std::printf(
        "%zu retargeted frames; radians: hand-set standard deviation | corpus mean | corpus standard deviation\n",
        poses.size());
    const auto deviation = [](const GaussianPosePrior& prior, int i) {
      return 1.0 / prior.squareRootInformation()(i, i);
    };
    for (int k = 1; k < model.numJoints(); ++k) {
      std::printf("%-12s", model.joint_names[k].c_str());
      for (int c = 0; c < 3; ++c) std::printf(" %5.2f", deviation(hand_set, 3 * k + c));
      std::printf(" |");
      for (int c = 0; c < 3; ++c) std::printf(" %5.2f", corpus.mean()[3 * k + c]);
      std::printf(" |");
      for (int c = 0; c < 3; ++c) std::printf(" %5.2f", deviation(corpus, 3 * k + c));
      std::printf("\n");
    }
  }
}
BENCHMARK(benchmarkPosePriorStatistics)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
}  // namespace humanfit

BENCHMARK_MAIN();
