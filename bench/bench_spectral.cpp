// Speed of the spectral stage: k smallest Laplace-Beltrami eigenpairs (Spectra shift-invert
// on a SimplicialLDLT; from k = 63 on in spectrum slices of 50 pairs, EigenpairOptions) on
// closed torus meshes of about 7k, 30k and 100k vertices and on the default body template,
// and a ZoomOut from 20 to 100 between the template and a posed body; the point-cloud
// Laplacian (build, and eigenpairs on a cloud of the template's size and of 100k points)
// and heat-method geodesics (prefactorisation and one query) on the 100k-vertex torus and
// a 100k-point cloud; the k0 = 20 functional map with and without its orientation term.
// Counters: cpu_s is the process CPU time of the timed region (all threads). Run by hand: ./bench_spectral [--skip-scipy] [--benchmark_filter=...]
//
// scipy comparison (optional, bench-only): when /usr/bin/python3 can import scipy (Debian
// 12: `apt-get install python3-scipy`, not a project dependency), each mesh eigenpair case
// (tori and template) also writes its L and M (CSC arrays, .npz) to a temporary file and
// times scipy.sparse.linalg.eigsh(L, k, M, sigma, which='LM', ncv, tol) in the same run:
// one call for all k pairs, with our first run's sigma (EigenpairSummary::shift), k, the
// subspace size our solver would use for k pairs in one run, and our tolerance; the
// timed region is the eigsh call, which includes its SuperLU factorisation of L - sigma M
// as ours includes its LDLT. Counters scipy_s, scipy_cpu_s, ratio = scipy wall / our wall
// (> 1: ours is faster) and eig_rel = max_i |ours_i - scipy_i| / max(|scipy_i|, 1e-6 scipy_k)
// (the floor keeps the zero eigenvalue from dividing by round-off); a summary table follows
// the benchmark output. Without scipy the program says so once and times ours only.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/model_io.h"
#include "humanfit/core/npz.h"
#include "humanfit/spectral/eigenpairs.h"
#include "humanfit/spectral/heat_geodesics.h"
#include "humanfit/spectral/map_conversion.h"
#include "humanfit/spectral/orientation_operator.h"
#include "humanfit/spectral/point_cloud_laplacian.h"
#include "humanfit/spectral/shape_matching.h"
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
    cloud.points.row(i) = (1 - r1 - r2) * mesh.vertices.row(mesh.faces(f, 0)) +
                          r1 * mesh.vertices.row(mesh.faces(f, 1)) + r2 * mesh.vertices.row(mesh.faces(f, 2));
  }
  return cloud;
}

// --- scipy comparison --------------------------------------------------------------------

bool scipy_enabled = false;  // set by main: not --skip-scipy and /usr/bin/python3 imports scipy

// Reads L and M (CSC arrays) and the solver settings from the .npz in argv[1], times eigsh
// (factorisation included) and prints "<wall s> <cpu s>" and then the k eigenvalues, ascending.
const char* const kScipyScript = R"(import sys, time, numpy, scipy.sparse, scipy.sparse.linalg
data = numpy.load(sys.argv[1])
n = int(data['n'])
def csc(name):
    return scipy.sparse.csc_matrix((data[name + '_data'], data[name + '_indices'], data[name + '_indptr']), shape=(n, n))
L, M = csc('L'), csc('M')
wall, cpu = time.perf_counter(), time.process_time()
values, vectors = scipy.sparse.linalg.eigsh(L, k=int(data['k']), M=M, sigma=float(data['sigma']), which='LM',
                                            ncv=int(data['ncv']), tol=float(data['tol']))
wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
print(wall, cpu)
print(' '.join(repr(float(v)) for v in numpy.sort(values)))
)";

NpyArray scalarArray(NpyArray::Type type, double value) {
  NpyArray array;
  array.type = type;
  array.numbers = {value};
  return array;
}

// `matrix` as the three CSC arrays <name>_data, <name>_indices, <name>_indptr of scipy.
void addCscArrays(std::map<std::string, NpyArray>& arrays, const std::string& name, SparseMatrix matrix) {
  matrix.makeCompressed();
  const std::size_t nonzeros = static_cast<std::size_t>(matrix.nonZeros());
  NpyArray& data = arrays[name + "_data"];
  data.type = NpyArray::Type::Float64;
  data.shape = {nonzeros};
  data.numbers.assign(matrix.valuePtr(), matrix.valuePtr() + nonzeros);
  NpyArray& indices = arrays[name + "_indices"];
  indices.type = NpyArray::Type::Int32;
  indices.shape = {nonzeros};
  indices.numbers.assign(matrix.innerIndexPtr(), matrix.innerIndexPtr() + nonzeros);
  NpyArray& indptr = arrays[name + "_indptr"];
  indptr.type = NpyArray::Type::Int32;
  indptr.shape = {static_cast<std::size_t>(matrix.outerSize()) + 1};
  indptr.numbers.assign(matrix.outerIndexPtr(), matrix.outerIndexPtr() + matrix.outerSize() + 1);
}

struct ScipyResult {
  bool ok = false;
  double wall = 0, cpu = 0;
  Eigen::VectorXd eigenvalues;
};

// scipy's eigsh on the same problem and settings as our laplacianEigenpairs call.
ScipyResult timeScipy(const SparseMatrix& laplacian, const SparseMatrix& mass, const EigenpairOptions& options,
                      double sigma) {
  const int n = static_cast<int>(laplacian.rows()), k = options.count;
  // The subspace our solver would use for all k pairs in one run, as ARPACK's ncv.
  const int subspace = lanczosSubspaceSize(options.subspace_size, k, n);
  std::map<std::string, NpyArray> arrays;
  addCscArrays(arrays, "L", laplacian);
  addCscArrays(arrays, "M", mass);
  arrays["n"] = scalarArray(NpyArray::Type::Int64, n);
  arrays["k"] = scalarArray(NpyArray::Type::Int64, k);
  arrays["ncv"] = scalarArray(NpyArray::Type::Int64, subspace);
  arrays["sigma"] = scalarArray(NpyArray::Type::Float64, sigma);
  arrays["tol"] = scalarArray(NpyArray::Type::Float64, options.tolerance);
  const std::string file = bench::temporaryStem("bench_spectral") + ".npz";
  writeNpz(file, arrays, /*compress=*/false);
  ScipyResult result;
  std::string output;
  const bool ran = bench::runPython(kScipyScript, file, output);
  std::remove(file.c_str());
  if (!ran) return result;
  std::istringstream lines(output);
  std::vector<double> values;
  lines >> result.wall >> result.cpu;
  for (double value; lines >> value;) values.push_back(value);
  if (!lines.eof() || static_cast<int>(values.size()) != k) return result;
  result.eigenvalues = Eigen::Map<const Eigen::VectorXd>(values.data(), k);
  result.ok = true;
  return result;
}

// max_i |ours_i - scipy_i| / max(|scipy_i|, 1e-6 |scipy_k|), both ascending.
double maxRelativeDifference(const Eigen::VectorXd& ours, const Eigen::VectorXd& scipy) {
  const double floor = 1e-6 * std::abs(scipy[scipy.size() - 1]);
  double worst = 0;
  for (int i = 0; i < ours.size(); ++i) {
    worst = std::max(worst, std::abs(ours[i] - scipy[i]) / std::max(std::abs(scipy[i]), floor));
  }
  return worst;
}

struct ComparisonRow {
  std::string name;
  int k = 0;
  double our_wall = 0, our_cpu = 0;
  ScipyResult scipy;
  double relative_difference = 0;
};
std::vector<ComparisonRow> comparison_rows;

void printComparisonTable() {
  if (comparison_rows.empty()) return;
  std::printf(
      "\nscipy.sparse.linalg.eigsh comparison (wall s / cpu s; ratio = scipy wall / our wall, > 1: ours "
      "faster; eig_rel = max relative eigenvalue difference)\n");
  std::printf("%-16s %4s | %17s | %17s | %6s %6s | %8s\n", "case", "k", "ours wall / cpu", "scipy wall / cpu", "ratio",
              "cpu r.", "eig_rel");
  for (const ComparisonRow& row : comparison_rows) {
    if (!row.scipy.ok) {
      std::printf("%-16s %4d | %7.3f / %7.3f | the scipy script failed (its error is above)\n", row.name.c_str(), row.k,
                  row.our_wall, row.our_cpu);
      continue;
    }
    std::printf("%-16s %4d | %7.3f / %7.3f | %7.3f / %7.3f | %6.2f %6.2f | %8.1e\n", row.name.c_str(), row.k,
                row.our_wall, row.our_cpu, row.scipy.wall, row.scipy.cpu, row.scipy.wall / row.our_wall,
                row.scipy.cpu / row.our_cpu, row.relative_difference);
  }
  std::fflush(stdout);
}

// --- eigenpair benchmarks ---------------------------------------------------------------

// Times our eigenpairs; with a non-empty `scipy_case` name (and scipy available) also
// scipy's eigsh on the same L, M and settings, outside our timed region.
void eigenpairs(benchmark::State& state, const SparseMatrix& laplacian, const SparseMatrix& mass,
                const std::string& scipy_case = "") {
  EigenpairOptions options;
  options.count = static_cast<int>(state.range(0));
  Eigenbasis basis;
  double wall = 0;
  const double cpu_start = bench::processCpuSeconds();
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    basis = laplacianEigenpairs(laplacian, mass, options);
    benchmark::DoNotOptimize(basis.eigenvalues.data());
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  const double cpu = (bench::processCpuSeconds() - cpu_start) / state.iterations();
  wall /= state.iterations();
  state.counters["cpu_s"] = cpu;
  state.counters["vertices"] = static_cast<double>(laplacian.rows());
  if (scipy_case.empty() || !scipy_enabled) return;
  ComparisonRow row;
  row.name = scipy_case;
  row.k = options.count;
  row.our_wall = wall;
  row.our_cpu = cpu;
  row.scipy = timeScipy(laplacian, mass, options, basis.summary.shift);
  if (row.scipy.ok) {
    row.relative_difference = maxRelativeDifference(basis.eigenvalues, row.scipy.eigenvalues);
    state.counters["scipy_s"] = row.scipy.wall;
    state.counters["scipy_cpu_s"] = row.scipy.cpu;
    state.counters["ratio"] = row.scipy.wall / wall;
    state.counters["eig_rel"] = row.relative_difference;
  }
  comparison_rows.push_back(row);
}

void eigenpairs(benchmark::State& state, const TriangleMesh& mesh, const std::string& scipy_case) {
  eigenpairs(state, cotangentLaplacian(mesh), massMatrix(mesh), scipy_case);
}

void BM_EigenpairsTorus(benchmark::State& state) {
  const int n = static_cast<int>(state.range(1));
  const TriangleMesh mesh = torus(2 * n, n / 2 + n / 4);  // 1.5 n^2 vertices
  eigenpairs(state, mesh, "torus " + std::to_string((mesh.numVertices() + 500) / 1000) + "k");
}
BENCHMARK(BM_EigenpairsTorus)
    ->ArgsProduct({{100, 200}, {68, 141, 258}})  // ~7k, 30k, 100k vertices
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

void BM_EigenpairsTemplate(benchmark::State& state) {
  eigenpairs(state, templateMesh(bench::defaultModel()), "template");
}
BENCHMARK(BM_EigenpairsTemplate)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_ZoomOutTemplateToPosed(benchmark::State& state) {
  BodyParameters parameters = BodyParameters::restPose(bench::defaultModel());
  parameters.pose.segment<3>(3 * bench::defaultModel().jointIndex("lowerarm_l")) = Eigen::Vector3d(0, 0, 0.7);
  SpectralShape source(templateMesh(bench::defaultModel())), target(posedMesh(bench::defaultModel(), parameters));
  const Eigenbasis source_basis = source.eigenbasis(100), target_basis = target.eigenbasis(100);
  // Start from the exact 20 x 20 map of the identity correspondence.
  Eigen::VectorXi identity(bench::defaultModel().numVertices());
  for (int i = 0; i < identity.size(); ++i) identity[i] = i;
  const Eigen::MatrixXd initial =
      functionalMapFromPointMap(identity, source_basis.eigenvectors, source.mass(), 20, target_basis.eigenvectors, 20);
  ZoomOutOptions options;
  options.final_size = 100;
  options.step = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const ZoomOutResult result = zoomOut(initial, source_basis, source.mass(), target_basis, options);
    benchmark::DoNotOptimize(result.point_map.data());
  }
}
BENCHMARK(BM_ZoomOutTemplateToPosed)->Arg(1)->Arg(5)->Unit(benchmark::kMillisecond)->Iterations(1);

// The pipeline's k0 = 20 functional map between the template and a posed body, with the
// pipeline's 120 descriptors (WKS and five landmark maps from 50 eigenpairs): Arg 0 without
// the orientation term, Arg 1 with it (its 2 x 120 operators included in the time).
void BM_FunctionalMapTemplateToPosed(benchmark::State& state) {
  BodyParameters parameters = BodyParameters::restPose(bench::defaultModel());
  parameters.pose.segment<3>(3 * bench::defaultModel().jointIndex("lowerarm_l")) = Eigen::Vector3d(0, 0, 0.7);
  SpectralShape source(templateMesh(bench::defaultModel())), target(posedMesh(bench::defaultModel(), parameters));
  const Eigenbasis source_basis = source.eigenbasis(50), target_basis = target.eigenbasis(50);
  MatchOptions match;
  const std::vector<int> landmarks = {0, 100, 200, 300, 400};
  const Eigen::MatrixXd source_descriptors = matchingDescriptors(source_basis, landmarks, match);
  const Eigen::MatrixXd target_descriptors = matchingDescriptors(target_basis, landmarks, match);
  const Eigenbasis source_small = truncateEigenbasis(source_basis, 20),
                   target_small = truncateEigenbasis(target_basis, 20);
  FunctionalMapOptions options = match.functional_map;
  if (state.range(0) == 0) options.orientation_weight = 0;
  const Points source_normals = outwardNormals(source), target_normals = outwardNormals(target);
  for (auto _ : state) {
    OrientationOperatorPairs orientation;
    if (options.orientation_weight > 0) {
      orientation.source = orientationOperators(triangleGradients(source, source_normals), source_small.eigenvectors,
                                                source.mass(), source_descriptors);
      orientation.target = orientationOperators(triangleGradients(target, target_normals), target_small.eigenvectors,
                                                target.mass(), target_descriptors);
    }
    const Eigen::MatrixXd map =
        estimateFunctionalMap(source_small, source.mass(), source.area(), source_descriptors, target_small,
                              target.mass(), target.area(), target_descriptors, options, nullptr, &orientation);
    benchmark::DoNotOptimize(map.data());
  }
}
BENCHMARK(BM_FunctionalMapTemplateToPosed)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);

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

int main(int argc, char** argv) {
  const bool skip_scipy = bench::takeFlag(argc, argv, "--skip-scipy");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  if (!skip_scipy) {
    scipy_enabled = bench::pythonCanImport("scipy.sparse.linalg");
    if (!scipy_enabled) {
      std::printf(
          "scipy comparison skipped: %s cannot import scipy (apt-get install python3-scipy); our timings "
          "only\n",
          bench::kPython);
      std::fflush(stdout);
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  printComparisonTable();
  benchmark::Shutdown();
  return 0;
}
