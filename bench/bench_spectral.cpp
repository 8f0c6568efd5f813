// Speed of the spectral stage: k smallest Laplace-Beltrami eigenpairs (Spectra shift-invert
// on a SimplicialLDLT) on closed torus meshes of about 7k, 30k and 100k vertices and on the
// default body template, and a ZoomOut from 20 to 100 between the template and a posed
// body; the point-cloud Laplacian (build, and eigenpairs on a cloud of the template's size
// and of 100k points) and heat-method geodesics (prefactorisation and one query) on the
// 100k-vertex torus and a 100k-point cloud. Counters: cpu_s is the process CPU time of the
// timed region (all threads). Run by hand: ./bench_spectral [--benchmark_filter=...]
// (scipy is not compared here: python3-scipy is not installed on the build machines.)
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/spectral/eigenpairs.h"
#include "humanfit/spectral/heat_geodesics.h"
#include "humanfit/spectral/map_conversion.h"
#include "humanfit/spectral/point_cloud_laplacian.h"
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

// `count` points uniform on the unit sphere, seeded.
PointCloud sphereCloud(int count) {
  std::mt19937 random(1);
  std::normal_distribution<double> normal(0, 1);
  PointCloud cloud;
  cloud.points.resize(count, 3);
  for (int i = 0; i < count; ++i) {
    cloud.points.row(i) = Eigen::RowVector3d(normal(random), normal(random), normal(random)).normalized();
  }
  return cloud;
}

// `count` points uniform on a posed body's surface (faces by area), seeded.
PointCloud bodyCloud(int count) {
  BodyParameters parameters = BodyParameters::restPose(bench::defaultModel());
  parameters.pose.segment<3>(3 * bench::defaultModel().jointIndex("lowerarm_l")) = Eigen::Vector3d(0, 0, 0.7);
  const TriangleMesh mesh = posedMesh(bench::defaultModel(), parameters);
  std::vector<double> cumulative(mesh.numFaces());
  double total = 0;
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0)).transpose();
    total += 0.5 * (mesh.vertices.row(mesh.faces(f, 1)).transpose() - a)
                       .cross(mesh.vertices.row(mesh.faces(f, 2)).transpose() - a)
                       .norm();
    cumulative[f] = total;
  }
  std::mt19937 random(2);
  std::uniform_real_distribution<double> uniform(0, 1);
  PointCloud cloud;
  cloud.points.resize(count, 3);
  for (int i = 0; i < count; ++i) {
    const int f = static_cast<int>(std::lower_bound(cumulative.begin(), cumulative.end(), total * uniform(random)) -
                                   cumulative.begin());
    double r1 = uniform(random), r2 = uniform(random);
    if (r1 + r2 > 1) r1 = 1 - r1, r2 = 1 - r2;
    cloud.points.row(i) = (1 - r1 - r2) * mesh.vertices.row(mesh.faces(f, 0)) + r1 * mesh.vertices.row(mesh.faces(f, 1)) +
                          r2 * mesh.vertices.row(mesh.faces(f, 2));
  }
  return cloud;
}

void eigenpairs(benchmark::State& state, const SparseMatrix& laplacian, const SparseMatrix& mass) {
  EigenpairOptions options;
  options.count = static_cast<int>(state.range(0));
  const double cpu_start = bench::processCpuSeconds();
  for (auto _ : state) {
    const Eigenbasis basis = laplacianEigenpairs(laplacian, mass, options);
    benchmark::DoNotOptimize(basis.eigenvalues.data());
  }
  state.counters["cpu_s"] = (bench::processCpuSeconds() - cpu_start) / state.iterations();
  state.counters["vertices"] = static_cast<double>(laplacian.rows());
}

void eigenpairs(benchmark::State& state, const TriangleMesh& mesh) {
  eigenpairs(state, cotangentLaplacian(mesh), massMatrix(mesh));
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

// Building L and M of a point cloud on the unit sphere (k = 30 neighbours, PCA normals).
void BM_PointCloudLaplacianSphere(benchmark::State& state) {
  const PointCloud cloud = sphereCloud(static_cast<int>(state.range(0)));
  const double cpu_start = bench::processCpuSeconds();
  for (auto _ : state) {
    const PointCloudOperators operators = pointCloudLaplacian(cloud);
    benchmark::DoNotOptimize(operators.laplacian.valuePtr());
  }
  state.counters["cpu_s"] = (bench::processCpuSeconds() - cpu_start) / state.iterations();
  state.counters["points"] = cloud.numPoints();
}
BENCHMARK(BM_PointCloudLaplacianSphere)->Arg(7000)->Arg(100000)->Unit(benchmark::kMillisecond)->Iterations(1);

// Eigenpairs of the point-cloud Laplacian: a body cloud with as many points as the template
// has vertices, and a 100k-point sphere cloud.
void BM_EigenpairsBodyCloud(benchmark::State& state) {
  const PointCloudOperators operators = pointCloudLaplacian(bodyCloud(bench::defaultModel().numVertices()));
  eigenpairs(state, operators.laplacian, operators.mass);
}
BENCHMARK(BM_EigenpairsBodyCloud)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_EigenpairsSphereCloud100k(benchmark::State& state) {
  const PointCloudOperators operators = pointCloudLaplacian(sphereCloud(100000));
  eigenpairs(state, operators.laplacian, operators.mass);
}
BENCHMARK(BM_EigenpairsSphereCloud100k)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond)->Iterations(1);

// Heat geodesics: range(0) = 0 times the set-up (operators and both factorisations),
// 1 times one single-source query on a prebuilt solver. range(1) = 0 the 100k-vertex torus,
// 1 a 100k-point sphere cloud.
void BM_HeatGeodesics(benchmark::State& state) {
  const bool query = state.range(0) == 1, cloud = state.range(1) == 1;
  const TriangleMesh mesh = cloud ? TriangleMesh{} : torus(2 * 258, 258 / 2 + 258 / 4);
  const PointCloud points = cloud ? sphereCloud(100000) : PointCloud{};
  auto build = [&] {
    return cloud ? std::make_unique<HeatGeodesics>(points, PointCloudLaplacianOptions{})
                 : std::make_unique<HeatGeodesics>(mesh);
  };
  std::unique_ptr<HeatGeodesics> prebuilt;
  if (query) prebuilt = build();
  const double cpu_start = bench::processCpuSeconds();
  for (auto _ : state) {
    if (query) {
      const Eigen::VectorXd distance = prebuilt->distances({0});
      benchmark::DoNotOptimize(distance.data());
    } else {
      const std::unique_ptr<HeatGeodesics> solver = build();
      benchmark::DoNotOptimize(solver.get());
    }
  }
  state.counters["cpu_s"] = (bench::processCpuSeconds() - cpu_start) / state.iterations();
  state.counters["vertices"] = cloud ? points.numPoints() : mesh.numVertices();
}
BENCHMARK(BM_HeatGeodesics)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
