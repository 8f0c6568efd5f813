// Forward pass timings: posed vertices without derivatives, and with Jet derivatives
// (the reference derivative) with respect to every pose, shape, translation and scale
// parameter, computed in chunks of 16 derivative directions per pass.
//
//   ./build/bench/bench_forward [--benchmark_filter=Smpl]
#include <benchmark/benchmark.h>
#include <ceres/jet.h>

#include <vector>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "bench_support.h"
#include "synthetic_model.h"

namespace {

using humanfit::BodyModel;

const BodyModel& smplSizedModel() {
  static const BodyModel model = humanfit::bench::smplSizedModel();
  return model;
}

// Models load on first use, so a filtered run only loads what it times.
using ModelSource = const BodyModel& (*)();

humanfit::BodyParameters somePose(const BodyModel& model) {
  humanfit::BodyParameters parameters = humanfit::BodyParameters::restPose(model);
  for (Eigen::Index i = 0; i < parameters.pose.size(); ++i) parameters.pose[i] = 0.1 * std::sin(1.7 * i);
  for (Eigen::Index i = 0; i < parameters.shape.size(); ++i) parameters.shape[i] = 0.5 * std::cos(0.9 * i);
  return parameters;
}

void forwardWithoutDerivatives(benchmark::State& state, ModelSource source, bool blend) {
  const BodyModel& model = source();
  const humanfit::BodyParameters parameters = somePose(model);
  humanfit::ForwardOptions options;
  options.use_pose_blend_shapes = blend;
  humanfit::BodyState<double> body;
  for (auto _ : state) {
    humanfit::evaluateBody<double>(model, parameters.shape.data(), static_cast<int>(parameters.shape.size()),
                                   parameters.pose.data(), parameters.translation.data(), parameters.scale, body,
                                   options);
    benchmark::DoNotOptimize(body.vertices.data());
  }
  state.counters["vertices"] = model.numVertices();
}

// One full Jacobian: ceil(#parameters / 16) Jet passes.
void forwardWithJetJacobian(benchmark::State& state, ModelSource source) {
  const BodyModel& model = source();
  using Jet = ceres::Jet<double, 16>;
  const humanfit::BodyParameters at = somePose(model);
  const int ns = static_cast<int>(at.shape.size()), np = static_cast<int>(at.pose.size());
  const int total = ns + np + 4;
  Eigen::VectorXd flat(total);
  flat << at.shape, at.pose, at.translation, at.scale;
  humanfit::BodyState<Jet> body;
  std::vector<Jet> x(total);
  for (auto _ : state) {
    for (int start = 0; start < total; start += 16) {
      for (int i = 0; i < total; ++i) {
        x[i] = Jet(flat[i]);
        if (i >= start && i < start + 16) x[i].v[i - start] = 1.0;
      }
      humanfit::evaluateBody<Jet>(model, x.data(), ns, x.data() + ns, x.data() + ns + np, x[total - 1], body);
      benchmark::DoNotOptimize(body.vertices.data());
    }
  }
  state.counters["parameters"] = total;
}

// The pose blend product P f alone (17 MB of float32 read once): the part of the forward
// pass bound by memory bandwidth rather than arithmetic.
void poseBlendProduct(benchmark::State& state) {
  const BodyModel& model = smplSizedModel();
  const std::vector<double> features(model.pose_directions.cols(), 0.01);
  std::vector<double> out(model.pose_directions.rows(), 0.0);
  for (auto _ : state) {
    model.pose_directions.addProductTo(features.data(), out.data());
    benchmark::DoNotOptimize(out.data());
  }
}

// The same product with the array in main memory, not in cache: between iterations (not
// timed) a 64 MB buffer is read, more than the last-level cache holds. A fitting loop,
// which touches the scan and its search trees between forward passes, sees this case.
void poseBlendProductFromMemory(benchmark::State& state) {
  const BodyModel& model = smplSizedModel();
  const std::vector<double> features(model.pose_directions.cols(), 0.01);
  std::vector<double> out(model.pose_directions.rows(), 0.0);
  const Eigen::VectorXf other = Eigen::VectorXf::Ones(16 << 20);
  for (auto _ : state) {
    state.PauseTiming();
    const float sum = other.sum();
    benchmark::DoNotOptimize(sum);
    state.ResumeTiming();
    model.pose_directions.addProductTo(features.data(), out.data());
    benchmark::DoNotOptimize(out.data());
  }
}

BENCHMARK_CAPTURE(forwardWithoutDerivatives, Smpl_sized_with_pose_blend, &smplSizedModel, true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(forwardWithoutDerivatives, Smpl_sized_no_pose_blend, &smplSizedModel, false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(forwardWithoutDerivatives, Default_model, &humanfit::bench::defaultModel, true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(poseBlendProduct)->Unit(benchmark::kMillisecond);
BENCHMARK(poseBlendProductFromMemory)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(forwardWithJetJacobian, Smpl_sized, &smplSizedModel)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(forwardWithJetJacobian, Default_model, &humanfit::bench::defaultModel)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
