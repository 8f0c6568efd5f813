// The fitter on 50k- and 200k-point virtual scans (uniform surface samples, 2 mm noise) of
// a random plausible body (randomPlausibleBody seed 3, scanner seed 3), fitted from the
// rest pose (initial alignment included) with the default FitOptions on 2 threads.
//
// Run: bench_fit [--benchmark_filter=...]
// Each run is one fit ("Time" is its wall time). Counters (seconds, wall time of the last
// run): alignment_s, one <stage>_s per stage of FitOptions, and cpu_s, the CPU seconds of
// the whole process per run (all threads; on a shared machine it tells work from waiting);
// vertex_error_mm and joint_error_mm, the mean distances between fitted and true vertices
// and joints. The last stage fits at most 10000 of the scan's points (FitOptions), so the
// 200k-point run mostly times the closest-point queries of the alignment and the residuals.
#include <benchmark/benchmark.h>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/fitting/fitter.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "bench_support.h"

namespace humanfit {
namespace {

void benchmarkFit(benchmark::State& state) {
  const BodyModel& model = bench::defaultModel();
  const BodyParameters truth = randomPlausibleBody(model, 3);
  VirtualScanOptions scan_options;
  scan_options.num_points = static_cast<int>(state.range(0));
  scan_options.noise_mm = 2.0;
  scan_options.seed = 3;
  FitInput input;
  input.points = virtualScanOfBody(model, truth, scan_options).cloud.points;
  FitOptions options;
  options.num_threads = 2;
  const Fitter fitter(model, options);
  const BodyState<double> expected = evaluateBody(model, truth);

  FitResult fit;
  double cpu_seconds = 0.0;
  for (auto _ : state) {
    const double cpu_start = bench::processCpuSeconds();
    fit = fitter.fit(input);
    cpu_seconds += bench::processCpuSeconds() - cpu_start;
    benchmark::DoNotOptimize(fit.mesh.vertices.data());
  }
  state.counters["alignment_s"] = fit.alignment_seconds;
  for (const FitStageReport& stage : fit.stages) state.counters[stage.name + "_s"] = stage.seconds;
  state.counters["cpu_s"] = cpu_seconds / static_cast<double>(state.iterations());
  state.counters["vertex_error_mm"] = 1000.0 * (fit.mesh.vertices - expected.vertices).rowwise().norm().mean();
  state.counters["joint_error_mm"] =
      1000.0 * (evaluateBody(model, fit.parameters).posed_joints - expected.posed_joints).rowwise().norm().mean();
}

BENCHMARK(benchmarkFit)->Arg(50000)->Arg(200000)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
}  // namespace humanfit

BENCHMARK_MAIN();
