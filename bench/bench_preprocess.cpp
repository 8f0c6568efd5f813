// Wall time of scan preprocessing (registration/scan_preprocessing.h, default options) on
// simulated scans of one random plausible body (randomPlausibleBody seed 3, 1 mm noise):
//   Mesh/N    a remeshed surface of about N vertices (another connectivity than the model's)
//   Cloud/N   N uniform surface samples (a point cloud without faces)
// The scans are made before the clock starts. Counters from the summary: working_vertices,
// clustered_vertices (of the clustered mesh decimated, or the thinned cloud sampled; 0:
// neither), refused_faces.
//
// HUMANFIT_BENCH_SCAN=FILE also times the preprocessing of that scan file, mesh or point
// cloud (BM_PreprocessFile).
//
// Run: bench_preprocess [--benchmark_filter=...] [--benchmark_repetitions=N].
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <map>
#include <string>
#include <utility>

#include "bench_support.h"
#include "registration_template.h"
#include "humanfit/core/mesh_io.h"
#include "humanfit/fitting/random_body.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "humanfit/registration/scan_preprocessing.h"

namespace humanfit {
namespace {

TriangleMesh simulatedScan(bool mesh, int size) {
  static std::map<std::pair<bool, int>, TriangleMesh> scans;
  auto found = scans.find({mesh, size});
  if (found != scans.end()) return found->second;
  const BodyModel& model = bench::defaultModel();
  VirtualScanOptions options;
  options.noise_mm = 1.0;
  options.seed = 3;
  if (mesh) {
    options.mode = ScanMode::RemeshedSurface;
    options.remesh_vertices = size;
  } else {
    options.num_points = size;
  }
  TriangleMesh scan = virtualScanOfBody(model, randomPlausibleBody(model, 3), options).mesh();
  if (!mesh) scan.faces.resize(0, 3);
  scan.normals.resize(0, 3);  // scanners deliver none
  return scans[{mesh, size}] = scan;
}

void preprocess(benchmark::State& state, const TriangleMesh& scan) {
  const TriangleMesh& reference = bench::sharedTemplate().mesh();
  PreprocessSummary summary;
  for (auto _ : state) {
    summary = preprocessScan(scan, reference).summary;
    benchmark::DoNotOptimize(summary);
  }
  state.counters["working_vertices"] = summary.working_vertices;
  state.counters["clustered_vertices"] = summary.working_clustered_vertices;
  state.counters["refused_faces"] = summary.working_refused_faces;
}

void BM_PreprocessMesh(benchmark::State& state) { preprocess(state, simulatedScan(true, state.range(0))); }
void BM_PreprocessCloud(benchmark::State& state) { preprocess(state, simulatedScan(false, state.range(0))); }
// A scan file, mesh or point cloud, with its normals when it has them.
void BM_PreprocessFile(benchmark::State& state, const std::string& path) {
  TriangleMesh scan;
  PointCloud cloud = readPointCloud(path, scan.faces);
  scan.vertices = std::move(cloud.points);
  scan.normals = std::move(cloud.normals);
  preprocess(state, scan);
}

BENCHMARK(BM_PreprocessMesh)->Arg(54000)->Arg(214000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_PreprocessCloud)->Arg(100000)->Arg(200000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace humanfit

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  if (const char* path = std::getenv("HUMANFIT_BENCH_SCAN")) {
    benchmark::RegisterBenchmark("BM_PreprocessFile", humanfit::BM_PreprocessFile, std::string(path))
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime()
        ->Iterations(1);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
