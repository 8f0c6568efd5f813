// Registration accuracy over the pose-diverse corpus (fitting/pose_corpus.h): people
// arms overhead, squatting, sitting, kneeling, crouching, twisting, on one leg, lying down,
// reaching, in a T-pose and jumping, rather than bench_registration's modest random angles
// about the A-pose. wideRandomPoses(model, N, seed) gives N poses of each of the 11
// families, capturedPoses() appends poses supplied by other code (retargeted motion
// capture), and corpusCases gives each pose a random shape (betas ~ N(0, 1), clipped to
// +-2.5) and heading, with the scan kind cycled over remesh, cloud and depth:
//   remesh  a mesh of another connectivity with as many vertices as the scan size
//   cloud   uniform surface samples (a point cloud without faces)
//   depth   four depth views with 4 holes, image resolution chosen for about that many
//           points, cameras where a rig for the standing person would be (scanCorpusCase)
// all with 2 mm noise. Each case is registered once with registerScan (default options,
// 2 threads). Error = distance between registered and true vertices, over all vertices, or
// for depth scans over the "seen" true vertices (within 1 cm of a scan point); "no fingers"
// leaves out the vertices skinned mostly to a finger or thumb joint (fingerVertices, 20% of
// the default model's vertices). A case is catastrophic when its 95th percentile error
// (all measured vertices) is over 5 cm; a case whose registration throws counts as
// catastrophic and is left out of the error figures.
//
// A case whose true body passes through itself (the self-check's interpenetration test,
// registration/self_check.h, on the truth: a retargeted CMU hand inside the thigh) is
// registered and printed like the others, marked "truth passes through itself"; no scan of
// a person looks like it, and a hand buried in the body is where no scan shows it. The
// summary gives the total over every case and over the cases with plausible truths.
//
// Then the motion-capture poses (capturedPoses): MakeHuman's 15 poses and frames of the
// three CMU takes, read from the assets the build used.
//
// Run: bench_registration_poses [--benchmark_filter=...]; HUMANFIT_BENCH_POSES_PER_FAMILY=N
// (default 6: 66 cases), HUMANFIT_BENCH_CMU_FRAMES=N per CMU take (default 5: with the 15
// MakeHuman poses, 96 cases in all), HUMANFIT_BENCH_SEED (default 1: the poses' and the cases' seed),
// HUMANFIT_BENCH_POINTS (default 20000); HUMANFIT_BENCH_ONLY=TEXT[,TEXT...] registers only the
// cases whose name contains one of the TEXTs (the others keep their shapes, headings and scans);
// HUMANFIT_BENCH_ORIENTATION_WEIGHT (default: the pipeline's) sets the spectral stage's
// orientation term (0 turns it off); HUMANFIT_BENCH_VERBOSE=1 also prints each registration's stages
// and where its error is: the joints whose fitted rotation is farthest from the truth's and
// the body parts (vertices by dominant joint) with the largest mean vertex error;
// HUMANFIT_BENCH_PREVIEWS=DIR writes each case's preview.png (registration_preview.h) as DIR/<case>.png (DIR made if
// missing), the case's '/' written '-'. Prints one line per case as it finishes, then a table per family and the total:
// cases, mean (over cases of the case's mean vertex error) and p95 (over all measured vertices of the cases) with and
// without fingers, worst case mean, catastrophic cases, seconds per case (wall, registration only). Counters: the same
// totals.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "bench_support.h"
#include "registration_template.h"
#include "humanfit/bodymodel/rotation.h"
#include "humanfit/fitting/pose_corpus.h"
#include "humanfit/fitting/virtual_scanner.h"
#include "humanfit/registration/registration.h"
#include "humanfit/registration/registration_preview.h"
#include "humanfit/registration/self_check.h"

namespace humanfit {
namespace {

using bench::environmentDouble;
using bench::environmentInt;
using bench::mean;
using bench::percentile95;
using bench::sharedTemplate;

// MakeHuman's 15 poses and HUMANFIT_BENCH_CMU_FRAMES (default 5) frames of each CMU take,
// retargeted (capturedPoses, pose_corpus.h), from the assets the build read.
std::vector<CorpusPose> motionCapturePoses(const BodyModel& model, uint64_t seed) {
  const std::string assets = HUMANFIT_BENCH_ASSETS;
  return capturedPoses(model, assets + "/poses/bvh", assets + "/../mocap/cmu",
                       environmentInt("HUMANFIT_BENCH_CMU_FRAMES", 5, 0), seed);
}

struct CaseResult {
  std::string name, family, kind, start, check;
  std::string truth_penetration;  // empty unless the true body passes through itself
  RegistrationStatus status = RegistrationStatus::Failed;
  int scan_points = 0;
  bool failed = false;
  std::vector<double> errors, errors_without_fingers;  // metres, per measured vertex
  double mean_all = 0, p95_all = 0, mean_no_fingers = 0, p95_no_fingers = 0, seconds = 0;
  bool catastrophic() const { return failed || p95_all > 0.05; }
  bool good() const { return !failed && p95_all <= 0.01; }
};

// Cases pooled: mean over cases of the case means, p95 over all their vertices.
struct Summary {
  int cases = 0, failed = 0, catastrophic = 0;
  int good = 0, good_flagged = 0;      // 95th percentile within 1 cm; of those, self-check not ok
  int checked_ok = 0, ok_but_bad = 0;  // self-check ok; of those, 95th percentile over 1 cm
  int flagged_catastrophic = 0;        // catastrophic and self-check not ok
  double mean_all = 0, p95_all = 0, mean_no_fingers = 0, p95_no_fingers = 0, worst_mean = 0, seconds = 0;
  double median_seconds = 0;
};

Summary summarise(const std::vector<const CaseResult*>& results) {
  Summary summary;
  std::vector<double> all, no_fingers, means, means_no_fingers, seconds;
  for (const CaseResult* r : results) {
    ++summary.cases;
    summary.failed += r->failed;
    summary.catastrophic += r->catastrophic();
    summary.seconds += r->seconds;
    seconds.push_back(r->seconds);
    const bool flagged = r->status != RegistrationStatus::Ok;
    summary.good += r->good();
    summary.good_flagged += r->good() && flagged;
    summary.checked_ok += !flagged;
    summary.ok_but_bad += !flagged && !r->good();
    summary.flagged_catastrophic += r->catastrophic() && flagged;
    if (r->failed) continue;
    all.insert(all.end(), r->errors.begin(), r->errors.end());
    no_fingers.insert(no_fingers.end(), r->errors_without_fingers.begin(), r->errors_without_fingers.end());
    means.push_back(r->mean_all);
    means_no_fingers.push_back(r->mean_no_fingers);
    summary.worst_mean = std::max(summary.worst_mean, r->mean_all);
  }
  summary.mean_all = mean(means);
  summary.mean_no_fingers = mean(means_no_fingers);
  summary.p95_all = percentile95(all);
  summary.p95_no_fingers = percentile95(no_fingers);
  if (summary.cases > 0) summary.seconds /= summary.cases;
  if (!seconds.empty()) {
    std::sort(seconds.begin(), seconds.end());
    summary.median_seconds = seconds[seconds.size() / 2];
  }
  return summary;
}

void printSummaryRow(const std::string& label, const Summary& s) {
  std::printf("%-16s %5d %8.2f %8.2f %8.2f %8.2f %8.2f %6d %6d %7.1f\n", label.c_str(), s.cases, 1000 * s.mean_all,
              1000 * s.p95_all, 1000 * s.mean_no_fingers, 1000 * s.p95_no_fingers, 1000 * s.worst_mean, s.catastrophic,
              s.failed, s.seconds);
}

// "calf_l 41 deg, ...": the `count` largest (value, joint) entries, each value times `scale`
// followed by `unit`.
std::string largestByJoint(const BodyModel& model, std::vector<std::pair<double, int>> entries, int count, double scale,
                           const char* unit) {
  std::sort(entries.rbegin(), entries.rend());
  std::string text;
  for (int i = 0; i < std::min<int>(count, static_cast<int>(entries.size())); ++i) {
    char entry[64];
    std::snprintf(entry, sizeof entry, "%s%s %.0f %s", i ? ", " : "", model.joint_names[entries[i].second].c_str(),
                  scale * entries[i].first, unit);
    text += entry;
  }
  return text;
}

// The `count` joints (fingers left out) whose fitted local rotation is farthest from the
// truth's, the angle of R_fit^T R_truth.
std::string largestJointErrors(const BodyModel& model, const BodyParameters& fitted, const BodyParameters& truth,
                               int count) {
  std::vector<std::pair<double, int>> angles;
  for (int j = 0; j < model.numJoints(); ++j) {
    if (isFingerJoint(model.joint_names[j])) continue;
    const Eigen::Matrix3d difference =
        axisAngleToRotation(fitted.pose.data() + 3 * j).transpose() * axisAngleToRotation(truth.pose.data() + 3 * j);
    angles.emplace_back(Eigen::AngleAxisd(difference).angle(), j);
  }
  return largestByJoint(model, std::move(angles), count, 180 / M_PI, "deg");
}

// "foot_l 83 mm, ...": the `count` parts (vertices by dominant joint) of largest mean error.
std::string largestPartErrors(const BodyModel& model, const std::vector<int>& measured,
                              const std::vector<double>& errors, int count) {
  const std::vector<int> parts = dominantJoints(model);
  std::vector<double> sum(model.numJoints(), 0.0);
  std::vector<int> vertices(model.numJoints(), 0);
  for (std::size_t i = 0; i < measured.size(); ++i) {
    if (parts[measured[i]] < 0) continue;
    sum[parts[measured[i]]] += errors[i];
    vertices[parts[measured[i]]] += 1;
  }
  std::vector<std::pair<double, int>> means;
  for (int j = 0; j < model.numJoints(); ++j) {
    if (vertices[j] > 0) means.emplace_back(sum[j] / vertices[j], j);
  }
  return largestByJoint(model, std::move(means), count, 1000, "mm");
}

CaseResult registerCase(const CorpusCase& c, const CorpusOptions& options,
                        const RegistrationOptions& registration_options, const std::vector<bool>& fingers, bool verbose,
                        const char* previews) {
  const BodyModel& model = bench::defaultModel();
  CaseResult result;
  result.name = c.name;
  result.family = c.family;
  result.kind = corpusScanKindName(c.kind);
  try {
    const VirtualScan scan = scanCorpusCase(model, c, options);
    result.scan_points = scan.numPoints();
    for (const PenetratingParts& pair :
         checkRegistration(model, scan.surface, scan.surface, c.truth).measures.penetrations) {
      result.truth_penetration +=
          (result.truth_penetration.empty() ? "" : ", ") + pair.part + " through " + pair.through;
    }
    TriangleMesh input = scan.mesh();
    input.normals.resize(0, 3);
    std::vector<int> measured(model.numVertices());
    std::iota(measured.begin(), measured.end(), 0);
    if (c.kind == CorpusScanKind::Depth) measured = scan.seenSurfaceVertices();
    const RegistrationResult registration = registerScan(sharedTemplate(), input, registration_options);
    result.seconds = registration.seconds;
    result.start = registration.chosen_start;
    result.status = registration.check.status;
    result.check = registration.check.oneLine();
    if (registration.partial.partial) result.check += " [taken as partial: " + registration.partial.reason + "]";
    for (int v : measured) {
      const double error = (registration.registered.vertices.row(v) - scan.surface.vertices.row(v)).norm();
      result.errors.push_back(error);
      if (!fingers[v]) result.errors_without_fingers.push_back(error);
    }
    if (verbose) {
      std::fprintf(stderr, "%s:\n%s", c.name.c_str(), registration.summary().c_str());
      std::fprintf(stderr, "    farthest joints from the truth: %s\n    largest errors by part: %s\n",
                   largestJointErrors(model, registration.parameters, c.truth, 6).c_str(),
                   largestPartErrors(model, measured, result.errors, 6).c_str());
    }
    if (previews) {
      std::string file = c.name;  // "cmu/131_01@f26" -> "cmu-131_01@f26"
      std::replace(file.begin(), file.end(), '/', '-');
      writeRegistrationPreview(std::string(previews) + "/" + file + ".png", registration, c.name);
    }
  } catch (const std::exception& error) {
    result.failed = true;
    result.start = std::string("error: ") + error.what();
  }
  result.mean_all = mean(result.errors);
  result.p95_all = percentile95(result.errors);
  result.mean_no_fingers = mean(result.errors_without_fingers);
  result.p95_no_fingers = percentile95(result.errors_without_fingers);
  return result;
}

void benchmarkRegistrationPoses(benchmark::State& state) {
  const BodyModel& model = bench::defaultModel();
  const int per_family = environmentInt("HUMANFIT_BENCH_POSES_PER_FAMILY", 6, 0);
  CorpusOptions options;
  options.seed = static_cast<uint64_t>(environmentInt("HUMANFIT_BENCH_SEED", 1, 0));
  options.scan_points = environmentInt("HUMANFIT_BENCH_POINTS", 20000, 100);
  const bool verbose = std::getenv("HUMANFIT_BENCH_VERBOSE") != nullptr;
  const char* previews = std::getenv("HUMANFIT_BENCH_PREVIEWS");
  RegistrationOptions registration_options;
  double& orientation_weight = registration_options.spectral.match.functional_map.orientation_weight;
  orientation_weight = environmentDouble("HUMANFIT_BENCH_ORIENTATION_WEIGHT", orientation_weight);
  std::vector<CorpusPose> poses = wideRandomPoses(model, per_family, options.seed);
  const std::vector<CorpusPose> captured = motionCapturePoses(model, options.seed);
  poses.insert(poses.end(), captured.begin(), captured.end());
  std::vector<CorpusCase> cases = corpusCases(model, poses, options);
  if (const char* only = std::getenv("HUMANFIT_BENCH_ONLY")) {
    std::vector<std::string> texts;
    std::stringstream list(only);
    for (std::string text; std::getline(list, text, ',');) texts.push_back(text);
    const auto unwanted = [&](const CorpusCase& c) {
      return std::none_of(texts.begin(), texts.end(),
                          [&](const std::string& text) { return c.name.find(text) != std::string::npos; });
    };
    cases.erase(std::remove_if(cases.begin(), cases.end(), unwanted), cases.end());
  }
  if (previews) std::filesystem::create_directories(previews);
  const std::vector<bool> fingers = fingerVertices(model);
  sharedTemplate();  // built before the first case's clock starts

  for (auto _ : state) {
    std::printf(
        "\n%zu cases (%d per family + %zu captured), seed %llu, %d scan points, %.1f mm noise, orientation weight %g; "
        "errors in mm\n",
        cases.size(), per_family, captured.size(), static_cast<unsigned long long>(options.seed), options.scan_points,
        options.noise_mm, orientation_weight);
    std::printf("%-22s %-7s %6s %8s %8s %8s %8s %7s  %s\n", "case", "kind", "points", "mean", "p95", "mean_nf",
                "p95_nf", "seconds", "start");
    std::fflush(stdout);
    std::vector<CaseResult> results;
    for (const CorpusCase& c : cases) {
      results.push_back(registerCase(c, options, registration_options, fingers, verbose, previews));
      const CaseResult& r = results.back();
      std::printf("%-22s %-7s %6d %8.2f %8.2f %8.2f %8.2f %7.1f  %s%s\n", r.name.c_str(), r.kind.c_str(), r.scan_points,
                  1000 * r.mean_all, 1000 * r.p95_all, 1000 * r.mean_no_fingers, 1000 * r.p95_no_fingers, r.seconds,
                  r.start.c_str(), r.catastrophic() ? "  CATASTROPHIC" : "");
      if (!r.failed) std::printf("%-22s self-check %s\n", "", r.check.c_str());
      if (!r.truth_penetration.empty()) {
        std::printf("%-22s truth passes through itself: %s\n", "", r.truth_penetration.c_str());
      }
      std::fflush(stdout);
    }

    // Families in order of first appearance, then the total.
    std::vector<std::string> families;
    std::map<std::string, std::vector<const CaseResult*>> by_family;
    std::vector<const CaseResult*> everything, plausible;
    for (const CaseResult& r : results) {
      if (by_family.find(r.family) == by_family.end()) families.push_back(r.family);
      by_family[r.family].push_back(&r);
      everything.push_back(&r);
      if (r.truth_penetration.empty()) plausible.push_back(&r);
    }
    std::printf("\n%-16s %5s %8s %8s %8s %8s %8s %6s %6s %7s\n", "family", "cases", "mean", "p95", "mean_nf", "p95_nf",
                "worst", "catas", "failed", "s/case");
    for (const std::string& family : families) printSummaryRow(family, summarise(by_family[family]));
    const Summary total = summarise(everything);
    printSummaryRow("total", total);
    const Summary total_plausible = summarise(plausible);
    printSummaryRow("plausible", total_plausible);
    std::printf(
        "(catastrophic: 95th percentile over 50 mm or registration failed; _nf: without finger vertices; "
        "plausible: the %d cases whose truth does not pass through itself)\n",
        total_plausible.cases);
    std::printf("median seconds per case %.1f (plausible %.1f)\n", total.median_seconds,
                total_plausible.median_seconds);
    for (const auto& [label, summary] : {std::pair("all cases", total), std::pair("plausible", total_plausible)}) {
      std::printf(
          "self-check, %s: %d of %d good cases (95th percentile within 10 mm) flagged; %d called ok, %d of them "
          "not good; %d of %d catastrophic cases flagged\n",
          label, summary.good_flagged, summary.good, summary.checked_ok, summary.ok_but_bad,
          summary.flagged_catastrophic, summary.catastrophic);
    }
    std::printf("\n");
    std::fflush(stdout);

    state.counters["cases"] = total.cases;
    state.counters["mean_mm"] = 1000 * total.mean_all;
    state.counters["p95_mm"] = 1000 * total.p95_all;
    state.counters["mean_nf_mm"] = 1000 * total.mean_no_fingers;
    state.counters["p95_nf_mm"] = 1000 * total.p95_no_fingers;
    state.counters["worst_case_mm"] = 1000 * total.worst_mean;
    state.counters["catastrophic"] = total.catastrophic;
    state.counters["s_per_case"] = total.seconds;
    state.counters["good_flagged"] = total.good_flagged;
    state.counters["ok_but_bad"] = total.ok_but_bad;
    state.counters["plausible_cases"] = total_plausible.cases;
    state.counters["plausible_catastrophic"] = total_plausible.catastrophic;
    state.counters["plausible_mean_mm"] = 1000 * total_plausible.mean_all;
    state.counters["plausible_mean_nf_mm"] = 1000 * total_plausible.mean_no_fingers;
  }
  state.SetLabel(std::to_string(cases.size()) + " cases, " + std::to_string(options.scan_points) + " points");
}

BENCHMARK(benchmarkRegistrationPoses)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
}  // namespace humanfit

BENCHMARK_MAIN();
