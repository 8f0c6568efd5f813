// Normal estimation: throughput (points per second) of PCA and robust IRLS on a
// 1-million-point cloud, and an accuracy table (mean and 90th-percentile angle error) of
// PCA, robust and LMS under the noise and outlier levels of the tests; and the time to
// orient the default body's normals over its nearest neighbours or its mesh edges.
//
// Run: bench_normals [--skip-accuracy] [--skip-open3d] [--benchmark_filter=...]
// The accuracy table is printed first, then the Google Benchmark timings: wall time per
// run ("Time"), and "cpu_s", the CPU seconds of the whole process (all threads) per run,
// which on a shared, loaded machine tells the work done from the waiting.
//
// Open3D comparison (optional, bench-only): when /usr/bin/python3 can import open3d
// (Debian 12: `apt-get install python3-open3d`, not a project dependency), the same
// 1M-point cloud is written to a temporary file and timed with Open3D's
// estimate_normals(KDTreeSearchParamKNN(16)) against our PCA (k = 16) on 1 and 2 threads,
// and the ratio printed.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>

#include "../tests/fitting/synthetic_surfaces.h"
#include "bench_support.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/fitting/normal_estimation.h"
#include "humanfit/fitting/normal_orientation.h"

namespace humanfit {
namespace {

const testing::SyntheticScan& millionPointSphere() {
  static const testing::SyntheticScan scan = [] {
    testing::SyntheticScan sphere = testing::sampleSphere(1000000, Eigen::Vector3d(2.0, 1.0, -3.0));
    testing::addNoise(sphere, 0.001);
    return sphere;
  }();
  return scan;
}

NormalEstimationOptions benchOptions(NormalMethod method, int num_threads) {
  NormalEstimationOptions options;
  options.method = method;
  options.k = 16;
  options.robust_iterations = 3;
  options.num_threads = num_threads;
  return options;
}

void benchmarkNormals(benchmark::State& state, NormalMethod method) {
  const testing::SyntheticScan& scan = millionPointSphere();
  const NormalEstimationOptions options = benchOptions(method, static_cast<int>(state.range(0)));
  const double cpu_start = bench::processCpuSeconds();
  for (auto _ : state) {
    const NormalEstimationResult result = estimateNormals(scan.points, options);
    benchmark::DoNotOptimize(result.normals.data());
  }
  state.counters["cpu_s"] = (bench::processCpuSeconds() - cpu_start) / state.iterations();
  state.SetItemsProcessed(state.iterations() * scan.points.rows());
}

void BM_PcaNormals(benchmark::State& state) { benchmarkNormals(state, NormalMethod::Pca); }
void BM_RobustNormals(benchmark::State& state) { benchmarkNormals(state, NormalMethod::Robust); }
BENCHMARK(BM_PcaNormals)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RobustNormals)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Orientation of the default body's PCA normals (k = 16): over the 12-nearest-neighbour
// graph (argument 0) or over the mesh's own edges (argument 1).
void BM_OrientBodyNormals(benchmark::State& state) {
  const BodyModel& model = bench::defaultModel();
  const TriangleMesh body = posedMesh(model, BodyParameters::restPose(model));
  const Points estimated = estimateNormals(body.vertices, benchOptions(NormalMethod::Pca, 1)).normals;
  NormalOrientationOptions options;
  if (state.range(0) == 1) options.faces = body.faces;
  for (auto _ : state) {
    Points normals = estimated;
    benchmark::DoNotOptimize(orientNormals(body.vertices, normals, options).num_flipped);
  }
  state.SetItemsProcessed(state.iterations() * body.vertices.rows());
}
BENCHMARK(BM_OrientBodyNormals)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void printAccuracyTable() {
  std::printf("accuracy (degrees, clean surface points; k = 30; outliers: 20%% near-surface + 10%% scattered)\n");
  std::printf("%-8s %-6s %-8s | %-15s | %-15s | %-15s\n", "surface", "noise", "outliers", "PCA mean/p90",
              "robust mean/p90", "LMS mean/p90");
  for (int surface = 0; surface < 3; ++surface) {
    for (double noise : {0.001, 0.005}) {
      for (bool outliers : {false, true}) {
        testing::SyntheticScan scan = surface == 0   ? testing::sampleSphere(20000)
                                      : surface == 1 ? testing::sampleCylinder(20000)
                                                     : testing::sampleCube(20000);
        testing::addNoise(scan, noise);
        if (outliers) {
          testing::addNearSurfaceOutliers(scan, 0.2);
          testing::addScatteredOutliers(scan, 0.1);
        }
        std::printf("%-8s %4.1f%%  %-8s",
                    surface == 0   ? "sphere"
                    : surface == 1 ? "cylinder"
                                   : "cube",
                    noise * 100, outliers ? "yes" : "no");
        for (NormalMethod method : {NormalMethod::Pca, NormalMethod::Robust, NormalMethod::Lms}) {
          NormalEstimationOptions options;
          options.method = method;
          options.k = 30;
          const std::vector<double> errors =
              testing::angleErrorsDegrees(scan, estimateNormals(scan.points, options).normals);
          std::printf(" | %6.2f / %6.2f", testing::mean(errors), testing::percentile(errors, 0.9));
        }
        std::printf("\n");
      }
    }
  }
  std::fflush(stdout);
}

// The Open3D timing script: reads the raw little-endian doubles (#P by 3), times
// estimate_normals with the 16 nearest neighbours (best of 2 runs) and prints
// "<wall seconds> <cpu seconds>".
const char* const kOpen3dScript = R"(import sys, time, numpy, open3d
points = numpy.fromfile(sys.argv[1], dtype='<f8').reshape(-1, 3)
cloud = open3d.geometry.PointCloud(open3d.utility.Vector3dVector(points))
best = None
for run in range(2):
    wall, cpu = time.perf_counter(), time.process_time()
    cloud.estimate_normals(open3d.geometry.KDTreeSearchParamKNN(16))
    timing = (time.perf_counter() - wall, time.process_time() - cpu)
    best = timing if best is None or timing[0] < best[0] else best
print(best[0], best[1])
)";

// Open3D's wall and CPU seconds on the cloud with num_threads OpenMP threads; false if
// the script failed.
bool timeOpen3d(const std::string& cloud_file, int num_threads, double& wall, double& cpu) {
  std::string output;
  if (!bench::runPython(kOpen3dScript, cloud_file, output, "OMP_NUM_THREADS=" + std::to_string(num_threads))) {
    return false;
  }
  return std::sscanf(output.c_str(), "%lf %lf", &wall, &cpu) == 2;
}

// Our PCA (k = 16) on the cloud: best wall time of 2 runs and its CPU seconds.
void timeOurPca(int num_threads, double& wall, double& cpu) {
  wall = 1e300;
  for (int run = 0; run < 2; ++run) {
    const double cpu_start = bench::processCpuSeconds();
    const auto start = std::chrono::steady_clock::now();
    const NormalEstimationResult result =
        estimateNormals(millionPointSphere().points, benchOptions(NormalMethod::Pca, num_threads));
    benchmark::DoNotOptimize(result.normals.data());
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (seconds < wall) wall = seconds, cpu = bench::processCpuSeconds() - cpu_start;
  }
}

void compareWithOpen3d() {
  if (!bench::pythonCanImport("open3d")) {
    std::printf("Open3D comparison skipped: %s cannot import open3d (apt-get install python3-open3d)\n",
                bench::kPython);
    std::fflush(stdout);
    return;
  }
  const std::string cloud_file = bench::temporaryStem("bench_normals") + ".f64";
  {
    const Points& points = millionPointSphere().points;  // row-major: x y z per point
    std::ofstream cloud(cloud_file, std::ios::binary);
    cloud.write(reinterpret_cast<const char*>(points.data()),
                static_cast<std::streamsize>(points.size() * sizeof(double)));
  }
  std::printf("Open3D comparison, 1M points, k = 16 (wall s / cpu s; ratio = Open3D wall / ours):\n");
  for (int num_threads : {1, 2}) {
    double open3d_wall = 0.0, open3d_cpu = 0.0;
    if (!timeOpen3d(cloud_file, num_threads, open3d_wall, open3d_cpu)) {
      std::printf("  %d thread(s): the Open3D script failed (its error is above); skipped\n", num_threads);
      continue;
    }
    double our_wall = 0.0, our_cpu = 0.0;
    timeOurPca(num_threads, our_wall, our_cpu);
    std::printf("  %d thread(s): Open3D %.3f / %.3f, our PCA %.3f / %.3f: ours is %.2fx as fast\n", num_threads,
                open3d_wall, open3d_cpu, our_wall, our_cpu, open3d_wall / our_wall);
  }
  std::fflush(stdout);
  std::remove(cloud_file.c_str());
}

}  // namespace
}  // namespace humanfit

int main(int argc, char** argv) {
  const bool skip_accuracy = humanfit::bench::takeFlag(argc, argv, "--skip-accuracy");
  const bool skip_open3d = humanfit::bench::takeFlag(argc, argv, "--skip-open3d");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  if (!skip_accuracy) humanfit::printAccuracyTable();
  benchmark::RunSpecifiedBenchmarks();
  if (!skip_open3d) humanfit::compareWithOpen3d();
  benchmark::Shutdown();
  return 0;
}
