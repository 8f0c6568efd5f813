// What preview.png costs a fit or registration (render/preview.h): the result's distances
// to the scan, drawing the six panels (960 x 440), encoding the PNG, writing it. The
// result is the default model's mesh (13,380 vertices) of a random plausible body
// (randomPlausibleBody seed 5); the scan is a virtual scan of it: uniform surface samples
// with normals (2 mm noise), or the posed body Loop-subdivided once or twice as a large
// mesh scan.
//
// Run: bench_preview [--benchmark_filter=...]
// Arguments: scan points (a cloud), or 0 and Loop levels (a mesh).
// "Time" is the wall time of one whole preview (writeFittedBodyPreview). Counters:
// distances_s, draw_s and encode_s, the wall seconds of those parts, run once more apart;
// bytes, the PNG's size.
//
// Measured (shared 2-core machine, load about 6, Release; CPU time, then wall time, of one
// preview; its PNG 77 to 117 kB):
//   cloud 20k points                   0.05 s CPU, 0.06-0.08 s wall
//   cloud 200k points (50k drawn)      0.10-0.13 s CPU, 0.12-0.22 s wall
//   mesh 54k vertices, 107k faces      0.09-0.14 s CPU, 0.14-0.23 s wall
//   mesh 214k vertices, 428k faces     0.39-0.51 s CPU, 0.46-0.80 s wall (distances: the
//                                      closest-point hierarchy of 428k faces, 0.3-0.5 s)
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>

#include "bench_support.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/rotation.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "humanfit/registration/loop_subdivision.h"
#include "humanfit/render/png_io.h"
#include "humanfit/render/preview.h"

namespace humanfit {
namespace {

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void benchmarkPreview(benchmark::State& state) {
  const BodyModel& model = bench::defaultModel();
  const BodyParameters body = randomPlausibleBody(model, 5);
  const TriangleMesh result = posedMesh(model, body);
  TriangleMesh scan;
  if (state.range(0) > 0) {
    VirtualScanOptions options;
    options.num_points = static_cast<int>(state.range(0));
    options.noise_mm = 2.0;
    options.include_normals = true;
    options.seed = 5;
    const PointCloud cloud = virtualScanOfBody(model, body, options).cloud;
    scan.vertices = cloud.points;
    scan.normals = cloud.normals;
  } else {
    scan = loopSubdivide(result, static_cast<int>(state.range(1)));
  }
  const Eigen::Matrix3d rotation = axisAngleToRotation(body.pose.data());
  const std::string path = (std::filesystem::temp_directory_path() / "humanfit_bench_preview.png").string();
  PreviewFile file;
  for (auto _ : state) {
    file = writeFittedBodyPreview(path, scan, result, rotation, {}, "bench");
    benchmark::DoNotOptimize(file.bytes);
  }
  auto start = std::chrono::steady_clock::now();
  const PreviewInput input = fittedBodyPreview(scan, result, rotation, {}, "bench");
  state.counters["distances_s"] = secondsSince(start);
  start = std::chrono::steady_clock::now();
  const Picture picture = renderPreview(input);
  state.counters["draw_s"] = secondsSince(start);
  start = std::chrono::steady_clock::now();
  benchmark::DoNotOptimize(encodePng(picture.image).size());
  state.counters["encode_s"] = secondsSince(start);
  state.counters["scan_points"] = scan.numVertices();
  state.counters["scan_faces"] = scan.numFaces();
  state.counters["bytes"] = static_cast<double>(file.bytes);
  std::filesystem::remove(path);
}

BENCHMARK(benchmarkPreview)
    ->Args({20000, 0})
    ->Args({200000, 0})
    ->Args({0, 1})
    ->Args({0, 2})
    ->Iterations(5)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace humanfit

BENCHMARK_MAIN();
