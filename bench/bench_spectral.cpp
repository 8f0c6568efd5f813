// Speed of the spectral stage: k smallest Laplace-Beltrami eigenpairs (Spectra shift-invert
// on a SimplicialLDLT) on closed torus meshes of about 7k, 30k and 100k vertices and on the
// default body template, and a ZoomOut from 20 to 100 between the template and a posed
// body. Run by hand: ./bench_spectral [--benchmark_filter=...]
// (scipy is not compared here: python3-scipy is not installed on the build machines.)
#include <benchmark/benchmark.h>

#include <cmath>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/spectral/eigenpairs.h"
#include "humanfit/spectral/map_conversion.h"
#include "humanfit/spectral/spectral_shape.h"
#include "humanfit/spectral/zoomout.h"
#include "bench_support.h"

namespace {

using namespace humanfit;

// Torus with radii 1 and 0.4, an n_major x n_minor grid of vertices.
TriangleMesh torus(int n_major, int n_minor) {
  TriangleMesh mesh;
  mesh.vertices.resize(n_major * n_minor, 3);
  mesh.faces.resize(2 * n_major * n_minor, 3);
  for (int i = 0; i < n_major; ++i) {
    for (int j = 0; j < n_minor; ++j) {
      const double u = 2 * M_PI * i / n_major, v = 2 * M_PI * j / n_minor;
      mesh.vertices.row(i * n_minor + j) << (1 + 0.4 * std::cos(v)) * std::cos(u), 0.4 * std::sin(v),
          (1 + 0.4 * std::cos(v)) * std::sin(u);
      const int a = i * n_minor + j, b = ((i + 1) % n_major) * n_minor + j;
      const int c = i * n_minor + (j + 1) % n_minor, d = ((i + 1) % n_major) * n_minor + (j + 1) % n_minor;
      mesh.faces.row(2 * a) << a, b, d;
      mesh.faces.row(2 * a + 1) << a, d, c;
    }
  }
  return mesh;
}

void eigenpairs(benchmark::State& state, const TriangleMesh& mesh) {
  const SparseMatrix laplacian = cotangentLaplacian(mesh);
  const SparseMatrix mass = massMatrix(mesh);
  EigenpairOptions options;
  options.count = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const Eigenbasis basis = laplacianEigenpairs(laplacian, mass, options);
    benchmark::DoNotOptimize(basis.eigenvalues.data());
  }
  state.counters["vertices"] = mesh.numVertices();
}

void BM_EigenpairsTorus(benchmark::State& state) {
  const int n = static_cast<int>(state.range(1));
  eigenpairs(state, torus(2 * n, n / 2 + n / 4));  // 1.5 n^2 vertices
}
BENCHMARK(BM_EigenpairsTorus)
    ->ArgsProduct({{100, 200}, {68, 141, 258}})  // ~7k, 30k, 100k vertices
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

void BM_EigenpairsTemplate(benchmark::State& state) { eigenpairs(state, templateMesh(bench::defaultModel())); }
BENCHMARK(BM_EigenpairsTemplate)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_ZoomOutTemplateToPosed(benchmark::State& state) {
  BodyParameters parameters = BodyParameters::restPose(bench::defaultModel());
  parameters.pose.segment<3>(3 * bench::defaultModel().jointIndex("lowerarm_l")) = Eigen::Vector3d(0, 0, 0.7);
  SpectralShape source(templateMesh(bench::defaultModel())), target(posedMesh(bench::defaultModel(), parameters));
  const Eigenbasis source_basis = source.eigenbasis(100), target_basis = target.eigenbasis(100);
  // Start from the exact 20 x 20 map of the identity correspondence.
  Eigen::VectorXi identity(bench::defaultModel().numVertices());
  for (int i = 0; i < identity.size(); ++i) identity[i] = i;
  const Eigen::MatrixXd initial = functionalMapFromPointMap(identity, source_basis.eigenvectors, source.mass(), 20,
                                                            target_basis.eigenvectors, 20);
  ZoomOutOptions options;
  options.final_size = 100;
  options.step = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const ZoomOutResult result = zoomOut(initial, source_basis, source.mass(), target_basis, options);
    benchmark::DoNotOptimize(result.point_map.data());
  }
}
BENCHMARK(BM_ZoomOutTemplateToPosed)->Arg(1)->Arg(5)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
