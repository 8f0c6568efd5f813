// Batch throughput on this machine: scans registered per hour by runBatch (the runner
// behind `humanfit register --manifest`) with `--jobs J --threads T`, J x T = the cores.
// The scans are the pose corpus' first cases (bench_registration_poses: one pose of each
// family, a random shape and heading, remeshed, cloud and depth-view scans of 20k points),
// simulated before the clock starts and registered in memory (no files written), so the
// figure is the pipeline's alone.
//
// Environment: HUMANFIT_BENCH_SCANS (8), HUMANFIT_BENCH_POINTS (20000), HUMANFIT_BENCH_SEED (1).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "bench_support.h"
#include "humanfit/fitting/pose_corpus.h"
#include "humanfit/registration/batch.h"
#include "registration_template.h"

namespace humanfit {
namespace {

using bench::environmentInt;

const std::vector<TriangleMesh>& corpusScans() {
  static const std::vector<TriangleMesh> scans = [] {
    const BodyModel& model = bench::defaultModel();
    CorpusOptions options;
    options.seed = static_cast<uint64_t>(environmentInt("HUMANFIT_BENCH_SEED", 1, 0));
    options.scan_points = environmentInt("HUMANFIT_BENCH_POINTS", 20000, 100);
    const std::vector<CorpusCase> cases = corpusCases(model, wideRandomPoses(model, 1, options.seed), options);
    const std::size_t count = std::min<std::size_t>(environmentInt("HUMANFIT_BENCH_SCANS", 8, 1), cases.size());
    std::vector<TriangleMesh> meshes;
    for (std::size_t c = 0; c < count; ++c) {
      TriangleMesh mesh = scanCorpusCase(model, cases[c], options).mesh();
      mesh.normals.resize(0, 3);
      meshes.push_back(std::move(mesh));
    }
    return meshes;
  }();
  return scans;
}

void benchmarkBatch(benchmark::State& state) {
  const int jobs = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const std::vector<TriangleMesh>& scans = corpusScans();
  const RegistrationTemplate& model_template = bench::sharedTemplate();
  std::vector<BatchItem> items(scans.size());
  for (std::size_t i = 0; i < items.size(); ++i) {
    items[i].index = static_cast<int>(i);
    items[i].line = static_cast<int>(i + 1);
    items[i].scan_path = "corpus case " + std::to_string(i);
  }
  RegistrationOptions options;
  options.num_threads = threads;
  BatchOptions batch;
  batch.jobs = jobs;
  const BatchJob job = [&](const BatchItem& item) -> BatchFields {
    const RegistrationResult result = registerScan(model_template, scans[item.index], options);
    return {{"check", registrationStatusName(result.check.status)}};
  };
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const BatchSummary summary = runBatch(items, job, {}, batch);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const int failed = summary.failed;
    state.counters["scans"] = static_cast<double>(items.size());
    state.counters["failed"] = failed;
    state.counters["scans_per_hour"] = 3600.0 * items.size() / seconds;
    std::printf("--jobs %d --threads %d: %zu scans in %.1f s, %.0f scans per hour, %d failed\n", jobs, threads,
                items.size(), seconds, 3600.0 * items.size() / seconds, failed);
  }
}

BENCHMARK(benchmarkBatch)
    ->ArgNames({"jobs", "threads"})
    ->Args({1, 2})
    ->Args({2, 1})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace
}  // namespace humanfit

BENCHMARK_MAIN();
