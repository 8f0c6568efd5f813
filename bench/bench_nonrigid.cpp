// The non-rigid refinement (registration/nonrigid_refinement.h) with the default options on
// 2 threads, against virtual scans (uniform surface samples, 2 mm noise, true normals) of a
// random plausible body (randomPlausibleBody seed 7), from a start of the same pose whose
// first four betas are off by +-0.08 (about 8.5 mm mean vertex error, as in
// nonrigid_refinement_test.cpp).
//
// Run: bench_nonrigid [--benchmark_filter=...]
// Arguments: scan points; Loop subdivision levels of the start (0: the 14k-vertex model).
// Each run is one refinement ("Time" is its wall time). Counters: cpu_s, CPU seconds of the
// process per run (all threads; on a shared machine it tells work from waiting);
// correspondences_s, factor_s, iterations_s, the wall seconds of those phases summed over
// the rounds; start_error_mm and error_mm, mean vertex distances to the truth (level 0) or
// to its surface (subdivided starts); flipped_faces_pct, faces turned by 90 degrees or more.
//
// Measured (shared 2-core machine, load about 3.6, Release):
//   50k points, 13.4k vertices       2.3 s wall, 2.2 s CPU; 8.46 -> 1.45 mm, 0 faces flipped
//   200k points, 13.4k vertices      4.3 s wall, 5.6 s CPU; 8.46 -> 1.69 mm
//   200k points, Loop-subdivided 53.5k vertices  10.1 s wall, 11.9 s CPU; 2.99 -> 0.51 mm
//   (to the true surface)
#include <benchmark/benchmark.h>

#include "bench_support.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/core/closest_point.h"
#include "humanfit/core/mesh_normals.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "humanfit/registration/loop_subdivision.h"
#include "humanfit/registration/nonrigid_refinement.h"

namespace humanfit {
namespace {

void benchmarkNonrigid(benchmark::State& state) {
  const BodyModel& model = bench::defaultModel();
  const BodyParameters truth = randomPlausibleBody(model, 7);
  BodyParameters start_parameters = truth;
  start_parameters.shape = Eigen::VectorXd::Zero(model.numShapeComponents());
  for (int k = 0; k < std::min<int>(truth.shape.size(), model.numShapeComponents()); ++k) {
    start_parameters.shape[k] = truth.shape[k];
  }
  const double offsets[] = {0.08, -0.08, 0.08, -0.08};
  for (int k = 0; k < 4 && k < start_parameters.shape.size(); ++k) start_parameters.shape[k] += offsets[k];
  const int levels = static_cast<int>(state.range(1));
  const TriangleMesh truth_mesh = posedMesh(model, truth);
  const TriangleMesh start = loopSubdivide(posedMesh(model, start_parameters), levels);

  VirtualScanOptions scan_options;
  scan_options.num_points = static_cast<int>(state.range(0));
  scan_options.noise_mm = 2.0;
  scan_options.include_normals = true;
  scan_options.seed = 12;
  const PointCloud scan = virtualScanOfBody(model, truth, scan_options).cloud;
  NonrigidOptions options;
  options.num_threads = 2;

  NonrigidResult result;
  double cpu_seconds = 0.0;
  for (auto _ : state) {
    const double cpu_start = bench::processCpuSeconds();
    result = refineNonrigid(start, scan, options);
    cpu_seconds += bench::processCpuSeconds() - cpu_start;
    benchmark::DoNotOptimize(result.mesh.vertices.data());
  }
  double correspondences = 0.0, factor = 0.0, iterations = 0.0;
  for (const NonrigidRoundReport& round : result.rounds) {
    correspondences += round.correspondence_seconds;
    factor += round.factorization_seconds;
    iterations += round.iteration_seconds;
  }
  auto errorMm = [&](const Points& vertices) {
    if (levels == 0) return 1000.0 * (vertices - truth_mesh.vertices).rowwise().norm().mean();
    const MeshClosestPoint surface(truth_mesh);
    std::vector<SurfacePoint> closest;
    surface.closestAll(vertices, closest);
    double sum = 0.0;
    for (const SurfacePoint& point : closest) sum += std::sqrt(point.squared_distance);
    return 1000.0 * sum / static_cast<double>(closest.size());
  };
  const Points before = faceNormals(start.vertices, start.faces),
               after = faceNormals(result.mesh.vertices, start.faces);
  int flipped = 0;
  for (int f = 0; f < start.numFaces(); ++f) flipped += before.row(f).dot(after.row(f)) <= 0.0 ? 1 : 0;
  state.counters["vertices"] = start.numVertices();
  state.counters["cpu_s"] = cpu_seconds / static_cast<double>(state.iterations());
  state.counters["correspondences_s"] = correspondences;
  state.counters["factor_s"] = factor;
  state.counters["iterations_s"] = iterations;
  state.counters["start_error_mm"] = errorMm(start.vertices);
  state.counters["error_mm"] = errorMm(result.mesh.vertices);
  state.counters["flipped_faces_pct"] = 100.0 * flipped / start.numFaces();
}

BENCHMARK(benchmarkNonrigid)
    ->Args({50000, 0})
    ->Args({200000, 0})
    ->Args({200000, 1})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace
}  // namespace humanfit

BENCHMARK_MAIN();
