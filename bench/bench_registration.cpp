// Accuracy and time per stage of the registration pipeline (registerScan, default options,
// 2 threads) over simulated scans of random plausible bodies (randomPlausibleBody seeds
// 1..N, scanner seed = body seed, 2 mm noise), of three kinds:
//   remesh  a mesh of another connectivity with as many vertices as the scan size
//   cloud   uniform surface samples (a point cloud without faces)
//   depth   four depth views with 4 holes, image resolution chosen for about that many points
// at 50k and 200k scan points. Error = distance between registered and true vertices;
// for depth scans over the "seen" true vertices (within 1 cm of a scan point).
//
// Run: bench_registration [--benchmark_filter=...]; HUMANFIT_BENCH_SCANS=N sets the scans
// per kind (default 20); HUMANFIT_BENCH_VERBOSE=1 prints each scan's error and stages. Each benchmark run registers the
// N scans once. Counters: mean_mm (mean over scans of the mean vertex error), p95_mm (95th percentile over all vertices
// of all scans), worst_scan_mm, seconds per scan (wall) in total and per stage.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <numeric>

#include "bench_support.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "humanfit/registration/registration.h"

namespace humanfit {
namespace {

enum Kind { kRemesh = 0, kCloud = 1, kDepth = 2 };

int scansPerKind() {
  const char* value = std::getenv("HUMANFIT_BENCH_SCANS");
  return value ? std::max(1, std::atoi(value)) : 20;
}

const RegistrationTemplate& sharedTemplate() {
  static const RegistrationTemplate shared(bench::defaultModel());
  return shared;
}

VirtualScanOptions scanOptions(int kind, int points, int seed) {
  VirtualScanOptions options;
  options.noise_mm = 2.0;
  options.seed = static_cast<uint64_t>(seed);
  if (kind == kRemesh) {
    options.mode = ScanMode::RemeshedSurface;
    options.remesh_vertices = points;
  } else if (kind == kCloud) {
    options.num_points = points;
  } else {
    options.mode = ScanMode::DepthViews;
    options.num_views = 4;
    options.num_holes = 4;
    // A standing body fills about 1/8 of a 640x480 view at 2.5 m: scale the image so the
    // four views give about `points` points.
    const double factor = std::sqrt(points / 4.0 / (640.0 * 480.0 / 8.0));
    options.image_width = static_cast<int>(640 * factor);
    options.image_height = static_cast<int>(480 * factor);
  }
  return options;
}

void benchmarkRegistration(benchmark::State& state) {
  const int kind = static_cast<int>(state.range(0));
  const int points = static_cast<int>(state.range(1));
  const int scans = scansPerKind();
  const BodyModel& model = bench::defaultModel();
  const RegistrationTemplate& shared = sharedTemplate();
  for (auto _ : state) {
    std::vector<double> all_errors;
    double mean_sum = 0, worst = 0, seconds = 0;
    std::map<std::string, double> stage_seconds;
    for (int seed = 1; seed <= scans; ++seed) {
      const VirtualScan scan =
          virtualScanOfBody(model, randomPlausibleBody(model, seed), scanOptions(kind, points, seed));
      TriangleMesh input = scan.mesh();
      input.normals.resize(0, 3);
      const RegistrationResult result = registerScan(shared, input);
      std::vector<int> measured(model.numVertices());
      std::iota(measured.begin(), measured.end(), 0);
      if (kind == kDepth) measured = scan.seenSurfaceVertices();
      double sum = 0;
      int count = 0;
      for (int v : measured) {
        const double error = (result.registered.vertices.row(v) - scan.surface.vertices.row(v)).norm();
        all_errors.push_back(error);
        sum += error;
        ++count;
      }
      if (std::getenv("HUMANFIT_BENCH_VERBOSE")) {
        std::fprintf(stderr, "seed %d: %.2f mm, start %s\n%s", seed, 1000 * sum / count, result.chosen_start.c_str(),
                     result.summary().c_str());
      }
      mean_sum += sum / count;
      worst = std::max(worst, sum / count);
      seconds += result.seconds;
      for (const StageTiming& stage : result.stages) stage_seconds[stage.name] += stage.seconds;
    }
    std::sort(all_errors.begin(), all_errors.end());
    state.counters["mean_mm"] = 1000 * mean_sum / scans;
    state.counters["p95_mm"] = 1000 * all_errors[static_cast<std::size_t>(0.95 * (all_errors.size() - 1))];
    state.counters["worst_scan_mm"] = 1000 * worst;
    state.counters["s_per_scan"] = seconds / scans;
    for (const auto& [name, total] : stage_seconds) state.counters[name + "_s"] = total / scans;
  }
  state.SetLabel(std::string(kind == kRemesh  ? "remesh"
                             : kind == kCloud ? "cloud"
                                              : "depth") +
                 ", " + std::to_string(scans) + " scans");
}

BENCHMARK(benchmarkRegistration)
    ->ArgsProduct({{kRemesh, kCloud, kDepth}, {50000, 200000}})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace
}  // namespace humanfit

BENCHMARK_MAIN();
