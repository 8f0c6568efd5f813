// The fitter's analytic body Jacobians (fitting/body_evaluation_callback.h): one Ceres
// evaluation's model pass with and without the derivatives of every vertex with respect
// to all pose, shape, translation and scale parameters. Compare with bench_forward's Jet
// figures (the reference derivative).
//
//   ./build/bench/bench_body_jacobian
#include <benchmark/benchmark.h>

#include <numeric>

#include "humanfit/bodymodel/model_io.h"
#include "humanfit/fitting/internal/body_evaluation_callback.h"
#include "bench_support.h"
#include "synthetic_model.h"

namespace {

using humanfit::BodyModel;
using ModelSource = const BodyModel& (*)();

// SMPL's size without its pose blend shapes (the fitter does not use them).
const BodyModel& smplSizedModel() {
  static const BodyModel model = [] {
    BodyModel smpl = humanfit::bench::smplSizedModel();
    smpl.pose_directions.resize(smpl.pose_directions.rows(), 0);
    return smpl;
  }();
  return model;
}

void modelPass(benchmark::State& state, ModelSource source, bool jacobians) {
  const BodyModel& model = source();
  humanfit::BodyParameters parameters = humanfit::BodyParameters::restPose(model);
  for (Eigen::Index i = 0; i < parameters.pose.size(); ++i) parameters.pose[i] = 0.1 * std::sin(1.7 * i);
  humanfit::BodyParameterBlocks blocks =
      humanfit::BodyParameterBlocks::fromParameters(model, parameters, std::min(10, model.numShapeComponents()));
  humanfit::BodyEvaluationCallback callback(model, blocks);
  std::vector<int> all(model.numVertices());
  std::iota(all.begin(), all.end(), 0);
  callback.setJacobianVertices(all);
  for (auto _ : state) {
    callback.evaluate(jacobians);
    benchmark::DoNotOptimize(callback.vertices().data());
  }
  state.counters["vertices"] = model.numVertices();
}

BENCHMARK_CAPTURE(modelPass, Smpl_sized_values, &smplSizedModel, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(modelPass, Smpl_sized_all_jacobians, &smplSizedModel, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(modelPass, Default_model_values, &humanfit::bench::defaultModel, false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(modelPass, Default_model_all_jacobians, &humanfit::bench::defaultModel, true)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
