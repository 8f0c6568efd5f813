// Normal estimation: throughput (points per second) of PCA and robust IRLS on a
// 1-million-point cloud, and an accuracy table (mean and 90th-percentile angle error) of
// PCA, robust and LMS under the noise and outlier levels of the tests.
// Run: bench_normals [--benchmark_filter=...]; the accuracy table is printed first.
#include <benchmark/benchmark.h>

#include <cstdio>

#include "../tests/fitting/synthetic_surfaces.h"
#include "humanfit/fitting/normal_estimation.h"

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

void benchmarkNormals(benchmark::State& state, NormalMethod method) {
  const testing::SyntheticScan& scan = millionPointSphere();
  NormalEstimationOptions options;
  options.method = method;
  options.k = 16;
  options.robust_iterations = 3;
  options.num_threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const NormalEstimationResult result = estimateNormals(scan.points, options);
    benchmark::DoNotOptimize(result.normals.data());
  }
  state.SetItemsProcessed(state.iterations() * scan.points.rows());
}

void BM_PcaNormals(benchmark::State& state) { benchmarkNormals(state, NormalMethod::Pca); }
void BM_RobustNormals(benchmark::State& state) { benchmarkNormals(state, NormalMethod::Robust); }
BENCHMARK(BM_PcaNormals)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RobustNormals)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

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
        std::printf("%-8s %4.1f%%  %-8s", surface == 0 ? "sphere" : surface == 1 ? "cylinder" : "cube", noise * 100,
                    outliers ? "yes" : "no");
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

}  // namespace
}  // namespace humanfit

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  humanfit::printAccuracyTable();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
