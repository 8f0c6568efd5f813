// Speed of the spatial queries every stage relies on: the k-d tree (build, nearest and
// k-nearest over 100k points) and MeshClosestPoint (build, refit, 10k closest-point
// queries on a 26,880-triangle sphere, about the size of a body model).
// Run: bench_nearest [--benchmark_filter=...]

#include <humanfit/core/closest_point.h>
#include <humanfit/core/kd_tree.h>

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

namespace humanfit {
namespace {

constexpr int kNumPoints = 100000;
constexpr int kNumPointQueries = 100000;
constexpr int kNumSurfaceQueries = 10000;

Points randomPoints(int count, unsigned seed) {
  std::mt19937 generator(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Points points(count, 3);
  for (int i = 0; i < count; ++i) {
    for (int j = 0; j < 3; ++j) points(i, j) = uniform(generator);
  }
  return points;
}

// A latitude-longitude sphere of radius 0.5 m: 2 * segments * (rings - 1) triangles.
TriangleMesh sphere(int rings, int segments) {
  TriangleMesh mesh;
  const int num_vertices = 2 + (rings - 1) * segments;
  mesh.vertices.resize(num_vertices, 3);
  mesh.vertices.row(0) << 0.0, 0.5, 0.0;
  mesh.vertices.row(num_vertices - 1) << 0.0, -0.5, 0.0;
  for (int ring = 1; ring < rings; ++ring) {
    const double polar = M_PI * ring / rings;
    for (int segment = 0; segment < segments; ++segment) {
      const double azimuth = 2.0 * M_PI * segment / segments;
      mesh.vertices.row(1 + (ring - 1) * segments + segment) << 0.5 * std::sin(polar) * std::cos(azimuth),
          0.5 * std::cos(polar), 0.5 * std::sin(polar) * std::sin(azimuth);
    }
  }
  auto vertex = [&](int ring, int segment) { return 1 + (ring - 1) * segments + segment % segments; };
  mesh.faces.resize(2 * segments * (rings - 1), 3);
  int f = 0;
  for (int segment = 0; segment < segments; ++segment) {
    mesh.faces.row(f++) << 0, vertex(1, segment + 1), vertex(1, segment);
    mesh.faces.row(f++) << num_vertices - 1, vertex(rings - 1, segment), vertex(rings - 1, segment + 1);
    for (int ring = 1; ring + 1 < rings; ++ring) {
      mesh.faces.row(f++) << vertex(ring, segment), vertex(ring, segment + 1), vertex(ring + 1, segment);
      mesh.faces.row(f++) << vertex(ring, segment + 1), vertex(ring + 1, segment + 1), vertex(ring + 1, segment);
    }
  }
  return mesh;
}

const TriangleMesh& bodySizedSphere() {
  static const TriangleMesh mesh = sphere(106, 128);  // 26,880 triangles
  return mesh;
}

// Scan-like queries: random directions at 0.45..0.55 m from the sphere's centre.
Points surfaceQueries(int count, unsigned seed) {
  std::mt19937 generator(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> radius(0.45, 0.55);
  Points queries(count, 3);
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d direction(normal(generator), normal(generator), normal(generator));
    queries.row(i) = radius(generator) * direction.normalized().transpose();
  }
  return queries;
}

void BM_KdTreeBuild(benchmark::State& state) {
  const Points points = randomPoints(kNumPoints, 1);
  for (auto _ : state) {
    KdTree tree(points);
    benchmark::DoNotOptimize(tree.size());
  }
  state.SetItemsProcessed(state.iterations() * kNumPoints);
}
BENCHMARK(BM_KdTreeBuild)->Unit(benchmark::kMillisecond);

void BM_KdTreeNearestOneByOne(benchmark::State& state) {
  const KdTree tree(randomPoints(kNumPoints, 1));
  const Points queries = randomPoints(kNumPointQueries, 2);
  for (auto _ : state) {
    long sum = 0;
    for (int q = 0; q < kNumPointQueries; ++q) sum += tree.nearest(queries.row(q).transpose());
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * kNumPointQueries);
}
BENCHMARK(BM_KdTreeNearestOneByOne)->Unit(benchmark::kMillisecond);

void BM_KdTreeNearestIndices(benchmark::State& state) {
  const KdTree tree(randomPoints(kNumPoints, 1));
  const Points queries = randomPoints(kNumPointQueries, 2);
  for (auto _ : state) {
    Eigen::VectorXd distances;
    const Eigen::VectorXi nearest = tree.nearestIndices(queries, &distances);
    benchmark::DoNotOptimize(nearest.data());
  }
  state.SetItemsProcessed(state.iterations() * kNumPointQueries);
}
BENCHMARK(BM_KdTreeNearestIndices)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_KdTreeKNearestAll(benchmark::State& state) {
  const KdTree tree(randomPoints(kNumPoints, 1));
  const Points queries = randomPoints(kNumPointQueries, 2);
  const int k = static_cast<int>(state.range(0));
  for (auto _ : state) {
    const NeighborIndices neighbors = tree.kNearestAll(queries, k);
    benchmark::DoNotOptimize(neighbors.data());
  }
  state.SetItemsProcessed(state.iterations() * kNumPointQueries);
}
BENCHMARK(BM_KdTreeKNearestAll)->Arg(8)->Arg(16)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MeshClosestPointBuild(benchmark::State& state) {
  const TriangleMesh& mesh = bodySizedSphere();
  for (auto _ : state) {
    MeshClosestPoint closest(mesh);
    benchmark::DoNotOptimize(closest.numFaces());
  }
  state.SetItemsProcessed(state.iterations() * mesh.numFaces());
}
BENCHMARK(BM_MeshClosestPointBuild)->Unit(benchmark::kMillisecond);

// update() after a small motion, as between two fitter iterations (a refit).
void BM_MeshClosestPointUpdate(benchmark::State& state) {
  const TriangleMesh& mesh = bodySizedSphere();
  MeshClosestPoint closest(mesh);
  const Points moved[2] = {mesh.vertices, mesh.vertices * 1.01};
  int iteration = 0;
  for (auto _ : state) closest.update(moved[iteration++ % 2]);
  state.SetItemsProcessed(state.iterations() * mesh.numFaces());
}
BENCHMARK(BM_MeshClosestPointUpdate)->Unit(benchmark::kMillisecond);

void BM_MeshClosestPointOneByOne(benchmark::State& state) {
  const MeshClosestPoint closest(bodySizedSphere());
  const Points queries = surfaceQueries(kNumSurfaceQueries, 3);
  for (auto _ : state) {
    double sum = 0.0;
    for (int q = 0; q < kNumSurfaceQueries; ++q) {
      sum += closest.closest(queries.row(q).transpose()).squared_distance;
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * kNumSurfaceQueries);
}
BENCHMARK(BM_MeshClosestPointOneByOne)->Unit(benchmark::kMillisecond);

void BM_MeshClosestPointAll(benchmark::State& state) {
  const MeshClosestPoint closest(bodySizedSphere());
  const Points queries = surfaceQueries(kNumSurfaceQueries, 3);
  std::vector<SurfacePoint> found;
  for (auto _ : state) {
    closest.closestAll(queries, found);
    benchmark::DoNotOptimize(found.data());
  }
  state.SetItemsProcessed(state.iterations() * kNumSurfaceQueries);
}
BENCHMARK(BM_MeshClosestPointAll)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace humanfit

BENCHMARK_MAIN();
