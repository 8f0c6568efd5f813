// Registration accuracy on partial scans of the pose-diverse corpus (fitting/pose_corpus.h):
// the people of wideRandomPoses (random shape and heading), each scanned
//   view         as one depth view (640x480, the corpus' camera placement for that
//                person, first view only): a random heading puts any side in front
// and, cycled over the poses, as one of three crops of a uniform cloud of
// HUMANFIT_BENCH_POINTS (default 20000) surface samples:
//   below_knees  the points below the lower knee joint removed
//   above_waist  the points above the pelvis joint removed
//   back         the points whose true normal faces away from the body's front
//                (the root's +Z) by more than 105 degrees removed
// all with 2 mm noise. Each scan is registered once with registerScan (default options,
// 2 threads). Errors are distances between registered and true vertices: "visible" over
// the true vertices within 1 cm of a scan point (VirtualScan::seenSurfaceVertices), "all"
// over every vertex. A case is catastrophic when the 95th percentile of "all" is over
// 5 cm or the registration throws.
//
// Run: bench_registration_partial; HUMANFIT_BENCH_POSES_PER_FAMILY=N (default 2: 22 people,
// 44 scans), HUMANFIT_BENCH_SEED (default 1), HUMANFIT_BENCH_POINTS (default 20000),
// HUMANFIT_BENCH_UP=1 tells the registration that +Y is up (RegistrationOptions'
// hypothesis.up), HUMANFIT_BENCH_WHOLE=1 that every scan is whole (PartialMode::Whole), HUMANFIT_BENCH_PARTIAL=1
// that every scan is partial (PartialMode::Partial, as --partial), HUMANFIT_BENCH_FROM_TRUTH=1
// starts the chamfer fit at the true body (what the fit and refinement reach from the best start),
// HUMANFIT_BENCH_ONLY=TEXT keeps the scans whose name contains TEXT, HUMANFIT_BENCH_FIRST=N the
// first N, HUMANFIT_BENCH_VERBOSE=1
// prints each registration's stages, HUMANFIT_BENCH_WRITE=FOLDER writes each scan and its true
// surface there as PLY, and the true body parameters as JSON. Prints one line per scan, then a table per kind:
// scans, mean visible error (over scans of the scan's mean), mean and p95 of all vertices,
// catastrophic scans, self-check ok, median seconds.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "bench_support.h"
#include "registration_template.h"
#include "humanfit/bodymodel/pose_io.h"
#include "humanfit/bodymodel/rotation.h"
#include "humanfit/core/mesh_io.h"
#include "humanfit/fitting/pose_corpus.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "humanfit/registration/registration.h"

namespace humanfit {
namespace {

using bench::environmentInt;
using bench::mean;
using bench::percentile95;
using bench::sharedTemplate;

enum class PartialKind { View, BelowKnees, AboveWaist, Back };
const char* kindName(PartialKind kind) {
  switch (kind) {
    case PartialKind::View:
      return "view";
    case PartialKind::BelowKnees:
      return "below_knees";
    case PartialKind::AboveWaist:
      return "above_waist";
    case PartialKind::Back:
      return "back";
  }
  return "";
}

// The scan's points (and their ground truth) for which keep(i) holds.
template <typename Keep>
VirtualScan keptPoints(const VirtualScan& scan, Keep keep) {
  std::vector<int> rows;
  for (int i = 0; i < scan.numPoints(); ++i) {
    if (keep(i)) rows.push_back(i);
  }
  VirtualScan kept = scan;
  const auto n = static_cast<Eigen::Index>(rows.size());
  kept.cloud.points.resize(n, 3);
  kept.cloud.normals.resize(0, 3);
  kept.source_faces.resize(n);
  kept.source_barycentric.resize(n, 3);
  for (Eigen::Index k = 0; k < n; ++k) {
    kept.cloud.points.row(k) = scan.cloud.points.row(rows[k]);
    kept.source_faces[k] = scan.source_faces[rows[k]];
    kept.source_barycentric.row(k) = scan.source_barycentric.row(rows[k]);
  }
  kept.view_indices.resize(0);
  kept.sensor_positions.resize(0, 3);
  return kept;
}

VirtualScan partialScan(const BodyModel& model, const CorpusCase& c, const CorpusOptions& corpus, PartialKind kind) {
  if (kind == PartialKind::View) {
    CorpusCase depth = c;
    depth.kind = CorpusScanKind::Depth;
    VirtualScanOptions options = corpusScanOptions(model, depth, corpus);
    options.partial = true;
    options.num_holes = 0;
    options.image_width = 640;
    options.image_height = 480;
    return virtualScanOfBody(model, c.truth, options);
  }
  CorpusCase cloud = c;
  cloud.kind = CorpusScanKind::Cloud;
  const VirtualScan scan = scanCorpusCase(model, cloud, corpus);
  const BodyState<double> body = evaluateBody(model, c.truth);
  const Points& joints = body.posed_joints;
  if (kind == PartialKind::BelowKnees) {
    const double knee = std::min(joints(model.jointIndex("calf_l"), 1), joints(model.jointIndex("calf_r"), 1));
    return keptPoints(scan, [&](int i) { return scan.cloud.points(i, 1) >= knee; });
  }
  if (kind == PartialKind::AboveWaist) {
    const double waist = joints(model.jointIndex("pelvis"), 1);
    return keptPoints(scan, [&](int i) { return scan.cloud.points(i, 1) <= waist; });
  }
  const Eigen::Vector3d front = axisAngleToRotation(c.truth.pose.data()) * Eigen::Vector3d::UnitZ();
  const Triangles& faces = scan.surface.faces;
  const Points& vertices = scan.surface.vertices;
  return keptPoints(scan, [&](int i) {
    const int f = scan.source_faces[i];
    if (f < 0) return true;
    const Eigen::Vector3d a = vertices.row(faces(f, 0)), b = vertices.row(faces(f, 1)), d = vertices.row(faces(f, 2));
    return (b - a).cross(d - a).normalized().dot(front) >= -0.26;  // cos 105 degrees
  });
}

struct ScanResult {
  std::string name, kind, start, check;
  RegistrationStatus status = RegistrationStatus::Failed;
  int points = 0;
  bool failed = false;
  std::vector<double> visible, all;  // metres per vertex
  double seconds = 0;
  bool catastrophic() const { return failed || percentile95(all) > 0.05; }
};

ScanResult registerPartial(const CorpusCase& c, const CorpusOptions& corpus, PartialKind kind, bool verbose) {
  const BodyModel& model = bench::defaultModel();
  ScanResult result;
  result.name = c.name + "/" + kindName(kind);
  result.kind = kindName(kind);
  try {
    const VirtualScan scan = partialScan(model, c, corpus, kind);
    result.points = scan.numPoints();
    TriangleMesh input;
    input.vertices = scan.cloud.points;
    if (const char* folder = std::getenv("HUMANFIT_BENCH_WRITE")) {
      std::string file = result.name;
      std::replace(file.begin(), file.end(), '/', '_');
      writePointCloud(scan.cloud, std::string(folder) + "/" + file + ".ply");
      writeMesh(scan.surface, std::string(folder) + "/" + file + ".truth.ply");
      std::ofstream(std::string(folder) + "/" + file + ".truth.json") << bodyParametersToJson(model, c.truth).dump(2);
    }
    RegistrationOptions options;
    if (std::getenv("HUMANFIT_BENCH_UP")) options.hypothesis.up = Eigen::Vector3d::UnitY();
    if (std::getenv("HUMANFIT_BENCH_WHOLE")) options.partial = PartialMode::Whole;
    if (std::getenv("HUMANFIT_BENCH_PARTIAL")) options.partial = PartialMode::Partial;
    if (std::getenv("HUMANFIT_BENCH_FROM_TRUTH")) options.initial_fit = c.truth;
    const RegistrationResult registration = registerScan(sharedTemplate(), input, options);
    result.seconds = registration.seconds;
    result.start = registration.chosen_start;
    result.status = registration.check.status;
    result.check = registration.check.oneLine();
    if (registration.partial.partial) result.check += " [taken as partial: " + registration.partial.reason + "]";
    const Eigen::VectorXd errors = (registration.registered.vertices - scan.surface.vertices).rowwise().norm();
    result.all.assign(errors.data(), errors.data() + errors.size());
    for (int v : scan.seenSurfaceVertices()) result.visible.push_back(errors[v]);
    if (verbose) std::fprintf(stderr, "%s:\n%s", result.name.c_str(), registration.summary().c_str());
  } catch (const std::exception& error) {
    result.failed = true;
    result.start = std::string("error: ") + error.what();
  }
  return result;
}

void printKindRow(const std::string& label, const std::vector<const ScanResult*>& results) {
  std::vector<double> visible_means, all_means, all, seconds;
  int catastrophic = 0, ok = 0, failed = 0;
  for (const ScanResult* r : results) {
    catastrophic += r->catastrophic();
    ok += r->status == RegistrationStatus::Ok;
    failed += r->failed;
    if (r->failed) continue;
    visible_means.push_back(mean(r->visible));
    all_means.push_back(mean(r->all));
    all.insert(all.end(), r->all.begin(), r->all.end());
    seconds.push_back(r->seconds);
  }
  std::sort(seconds.begin(), seconds.end());
  std::printf("%-12s %5zu %9.2f %9.2f %9.2f %6d %6d %4d %7.1f\n", label.c_str(), results.size(),
              1000 * mean(visible_means), 1000 * mean(all_means), 1000 * percentile95(all), catastrophic, failed, ok,
              seconds.empty() ? 0.0 : seconds[seconds.size() / 2]);
}

void benchmarkRegistrationPartial(benchmark::State& state) {
  const BodyModel& model = bench::defaultModel();
  const int per_family = environmentInt("HUMANFIT_BENCH_POSES_PER_FAMILY", 2, 1);
  CorpusOptions corpus;
  corpus.seed = static_cast<uint64_t>(environmentInt("HUMANFIT_BENCH_SEED", 1, 0));
  corpus.scan_points = environmentInt("HUMANFIT_BENCH_POINTS", 20000, 100);
  const bool verbose = std::getenv("HUMANFIT_BENCH_VERBOSE") != nullptr;
  const std::vector<CorpusCase> cases = corpusCases(model, wideRandomPoses(model, per_family, corpus.seed), corpus);
  const PartialKind crops[] = {PartialKind::BelowKnees, PartialKind::AboveWaist, PartialKind::Back};
  std::vector<std::pair<const CorpusCase*, PartialKind>> scans;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    scans.emplace_back(&cases[i], PartialKind::View);
    scans.emplace_back(&cases[i], crops[i % 3]);
  }
  if (const char* only = std::getenv("HUMANFIT_BENCH_ONLY")) {
    scans.erase(std::remove_if(scans.begin(), scans.end(),
                               [&](const auto& s) {
                                 return (s.first->name + "/" + kindName(s.second)).find(only) == std::string::npos;
                               }),
                scans.end());
  }
  const int first = environmentInt("HUMANFIT_BENCH_FIRST", 0, 0);
  if (first > 0 && static_cast<std::size_t>(first) < scans.size()) scans.resize(first);
  sharedTemplate();

  for (auto _ : state) {
    std::printf("\n%zu scans of %zu people, seed %llu, %d cloud points, %.1f mm noise; errors in mm\n", scans.size(),
                cases.size(), static_cast<unsigned long long>(corpus.seed), corpus.scan_points, corpus.noise_mm);
    std::printf("%-28s %6s %8s %8s %8s %7s  %s\n", "scan", "points", "visible", "all", "p95_all", "seconds", "start");
    std::fflush(stdout);
    std::vector<ScanResult> results;
    for (const auto& [c, kind] : scans) {
      results.push_back(registerPartial(*c, corpus, kind, verbose));
      const ScanResult& r = results.back();
      std::printf("%-28s %6d %8.2f %8.2f %8.2f %7.1f  %s%s\n", r.name.c_str(), r.points, 1000 * mean(r.visible),
                  1000 * mean(r.all), 1000 * percentile95(r.all), r.seconds, r.start.c_str(),
                  r.catastrophic() ? "  CATASTROPHIC" : "");
      if (!r.failed) std::printf("%-28s self-check %s\n", "", r.check.c_str());
      std::fflush(stdout);
    }
    std::map<std::string, std::vector<const ScanResult*>> by_kind;
    std::vector<const ScanResult*> everything;
    for (const ScanResult& r : results) {
      by_kind[r.kind].push_back(&r);
      everything.push_back(&r);
    }
    std::printf("\n%-12s %5s %9s %9s %9s %6s %6s %4s %7s\n", "kind", "scans", "visible", "all", "p95_all", "catas",
                "failed", "ok", "median_s");
    for (const auto& [kind, rows] : by_kind) printKindRow(kind, rows);
    printKindRow("total", everything);
    std::printf(
        "(visible: mean over scans of the mean error of the vertices within 1 cm of the scan; all: every "
        "vertex; catastrophic: p95 of all over 50 mm or failed; ok: self-check ok)\n\n");
    std::fflush(stdout);
    int catastrophic = 0;
    std::vector<double> visible_means;
    for (const ScanResult* r : everything) {
      catastrophic += r->catastrophic();
      if (!r->failed) visible_means.push_back(mean(r->visible));
    }
    state.counters["scans"] = static_cast<double>(everything.size());
    state.counters["visible_mm"] = 1000 * mean(visible_means);
    state.counters["catastrophic"] = catastrophic;
  }
}

BENCHMARK(benchmarkRegistrationPartial)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
}  // namespace humanfit

BENCHMARK_MAIN();
