#include "humanfit/registration/registration.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <iomanip>
#include <mutex>
#include <numeric>
#include <sstream>

#include "humanfit/bodymodel/body_transform.h"
#include "humanfit/core/closest_point.h"
#include "humanfit/core/error.h"
#include "humanfit/core/internal/option_checks.h"
#include "humanfit/core/parallel_for.h"
#include "humanfit/core/statistics.h"
#include "humanfit/registration/loop_subdivision.h"
#include "number_text.h"

namespace humanfit {
namespace {

using Clock = std::chrono::steady_clock;

// The fewest reliable map correspondences the correspondence fit is started from.
constexpr std::size_t kMinimumCorrespondences = 10;
// Partial scans: refinement pulls a vertex to the scan only when its scan point is this near
// (metres): the fit has placed it, so farther pairs are ones the scan did not see.
constexpr double kPartialRefinementSupport = 0.03;

double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// Progress of one stage reported under the pipeline's stage name.
ProgressCallback stageProgress(const ProgressCallback& progress, const std::string& stage) {
  if (!progress) return {};
  return [progress, stage](const std::string& detail, double fraction) { progress(stage + ": " + detail, fraction); };
}

Eigen::VectorXd distancesToSurface(const TriangleMesh& surface, const Points& points) {
  const MeshClosestPoint closest(surface);
  std::vector<SurfacePoint> hits;
  closest.closestAll(points, hits);
  Eigen::VectorXd distances(points.rows());
  for (Eigen::Index i = 0; i < points.rows(); ++i) distances[i] = std::sqrt(hits[i].squared_distance);
  return distances;
}

TriangleMesh scaled(TriangleMesh mesh, double factor) {
  mesh.vertices *= factor;
  return mesh;
}

// Umeyama rigid transform (no scale) taking `from` rows onto `to` rows.
Eigen::Matrix4d rigidFit(const Points& from, const Points& to) {
  return Eigen::umeyama(from.transpose(), to.transpose(), false);
}

}  // namespace

Initialisation parseInitialisation(const std::string& name) {
  if (name == "spectral") return Initialisation::Spectral;
  if (name == "alignment") return Initialisation::Alignment;
  throw Error("unknown initialisation '" + name + "'; expected 'spectral' or 'alignment'");
}

std::string initialisationName(Initialisation initialisation) {
  return initialisation == Initialisation::Spectral ? "spectral" : "alignment";
}

FitOptions RegistrationOptions::defaultCorrespondenceFit() {
  FitOptions options;
  // The map's correspondences carry this fit; 3000 scan points are plenty for the chamfer
  // terms' supporting role (the chamfer fit that follows uses more).
  FitStageOptions rigid;
  rigid.name = "rigid";
  rigid.iterations = 8;
  rigid.refresh_every = 4;
  rigid.max_points = 3000;
  FitStageOptions pose;
  pose.name = "pose";
  pose.fit_pose = true;
  pose.iterations = 20;
  pose.refresh_every = 5;
  pose.max_points = 3000;
  FitStageOptions pose_shape = pose;
  pose_shape.name = "pose+shape";
  pose_shape.fit_shape = true;
  pose_shape.iterations = 15;
  options.stages = {rigid, pose, pose_shape};
  options.landmarks = {1.0, LossType::Cauchy, 0.03, false};
  options.scan_to_model.weight = 0.3;
  options.model_to_scan.weight = 0.03;
  return options;
}

RegistrationOptions partialRegistrationOptions(RegistrationOptions options) {
  options.correspondence_fit.partial = true;
  options.chamfer_fit.partial = true;
  options.refinement.max_model_to_scan_distance = kPartialRefinementSupport;
  options.refinement.unpaired_anchor_weight = 1.0;
  options.self_check.partial = true;
  options.hypothesis.score.partial = true;
  return options;
}

DistanceStatistics distanceStatistics(const Eigen::VectorXd& distances) {
  DistanceStatistics statistics;
  statistics.count = static_cast<int>(distances.size());
  if (distances.size() == 0) return statistics;
  const std::vector<double> values(distances.data(), distances.data() + distances.size());
  statistics.mean = distances.mean();
  statistics.median = median(values);
  statistics.p95 = quantile(values, 0.95);
  statistics.max = distances.maxCoeff();
  return statistics;
}

RegistrationTemplate::RegistrationTemplate(const BodyModel& model, const SpectralInitialisationOptions& spectral,
                                           const ExtremityOptions& extremity_options)
    : model_(model), mesh_(templateMesh(model)) {
  const auto start = Clock::now();
  validateBodyModel(model);
  validateSpectralInitialisationOptions(spectral);
  validateExtremityOptions(extremity_options);
  shape_ = std::make_unique<SpectralShape>(mesh_);
  const MatchOptions& match = spectral.match;
  shape_->eigenbasis(std::max(match.final_size, match.descriptor_basis_size), match.eigenpairs);
  shape_->mass();
  shape_->area();
  extremities_ = orderLeftRight(findExtremities(mesh_, extremity_options), mesh_.vertices);
  triples_ = orientationTriples(model);
  seconds_ = secondsSince(start);
}

std::string RegistrationResult::summary() const {
  std::ostringstream out;
  out << std::fixed;
  for (const StageTiming& stage : stages) {
    out << std::setprecision(1) << std::setw(7) << stage.seconds << " s  " << stage.name << ": " << stage.detail
        << "\n";
  }
  out << std::setprecision(2) << "scan to fitted mesh: mean " << fitted_distances.mean * scan.scale * 1000
      << " mm, scan to registered mesh: mean " << registered_distances.mean * scan.scale * 1000 << " mm, 95% "
      << registered_distances.p95 * scan.scale * 1000 << " mm over the " << registered_distances.count
      << " points kept (" << set_aside_points << " set aside); " << std::setprecision(1) << seconds << " s\n";
  return out.str();
}

ExtremityResult scanExtremities(const PreparedScan& prepared, const ExtremityOptions& options) {
  return findExtremitiesWithDetails(prepared.working, options);
}

SpectralCorrespondences spectralStage(const RegistrationTemplate& model_template, const PreparedScan& prepared,
                                      const Extremities& scan_extremities, const SpectralInitialisationOptions& options,
                                      const ProgressCallback& progress) {
  // A mesh scan's working shape is a decimated mesh; a point cloud's a subsampled cloud.
  SpectralShape scan_shape =
      prepared.working.numFaces() > 0
          ? SpectralShape(prepared.working)
          : SpectralShape::fromPointCloud(PointCloud{prepared.working.vertices, prepared.working.normals, {}, {}});
  const Extremities& ordered = model_template.extremities();
  const ExtremityVertices template_landmarks = {ordered.head, ordered.hands[0], ordered.hands[1], ordered.feet[0],
                                                ordered.feet[1]};
  const ExtremityVertices scan_landmarks = {scan_extremities.head, scan_extremities.hands[0], scan_extremities.hands[1],
                                            scan_extremities.feet[0], scan_extremities.feet[1]};
  SpectralCorrespondences result =
      spectralCorrespondences(model_template.triples(), model_template.spectralShape(), scan_shape,
                              prepared.working.normals, template_landmarks, scan_landmarks, options, progress);
  for (Eigen::Index v = 0; v < result.template_to_scan.size(); ++v) {
    if (result.template_to_scan[v] >= 0)
      result.template_to_scan[v] = prepared.working_to_mesh[result.template_to_scan[v]];
  }
  for (int& landmark : result.scan_landmarks) landmark = prepared.working_to_mesh[landmark];
  return result;
}

FitResult fitToCorrespondences(const BodyModel& model, const PreparedScan& prepared,
                               const std::map<int, Eigen::Vector3d>& correspondences, const FitOptions& options,
                               const ProgressCallback& progress) {
  if (correspondences.size() < 3) {
    throw Error("the body cannot be placed from " + std::to_string(correspondences.size()) +
                " landmark correspondence(s): at least 3 are needed; give more landmarks (--landmarks), or none to "
                "let the pipeline find its own start");
  }
  Points from(static_cast<Eigen::Index>(correspondences.size()), 3), to(from.rows(), 3);
  Eigen::Index row = 0;
  for (const auto& [vertex, position] : correspondences) {
    if (vertex < 0 || vertex >= model.numVertices()) {
      throw Error("landmark model vertex " + std::to_string(vertex) + " is outside 0.." +
                  std::to_string(model.numVertices() - 1));
    }
    from.row(row) = model.template_vertices.row(vertex);
    to.row(row++) = position.transpose();
  }
  Eigen::Matrix4d transform = rigidFit(from, to);
  if (from.rows() >= 10) {  // once more without the worst 20% of the pairs
    const Points moved =
        ((from * transform.topLeftCorner<3, 3>().transpose()).rowwise() + transform.topRightCorner<3, 1>().transpose());
    const Eigen::VectorXd residual = (moved - to).rowwise().norm();
    std::vector<Eigen::Index> order(residual.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return residual[a] < residual[b]; });
    const Eigen::Index kept = std::max<Eigen::Index>(3, static_cast<Eigen::Index>(0.8 * order.size()));
    Points kept_from(kept, 3), kept_to(kept, 3);
    for (Eigen::Index k = 0; k < kept; ++k) {
      kept_from.row(k) = from.row(order[k]);
      kept_to.row(k) = to.row(order[k]);
    }
    transform = rigidFit(kept_from, kept_to);
  }
  FitInput input;
  input.points = prepared.mesh.vertices;
  input.normals = prepared.mesh.normals;
  input.landmarks = correspondences;
  input.initial = transformBodyParameters(model, BodyParameters::restPose(model), transform.topLeftCorner<3, 3>(), 1.0,
                                          transform.topRightCorner<3, 1>());
  return Fitter(model, options).fit(input, progress);
}

namespace {

// The spectral stages (2-3) and the fit to the map's correspondences (4a); returns the
// fit, or nothing when the map has too few reliable correspondences to place the body.
std::optional<BodyParameters> spectralStart(const RegistrationTemplate& model_template,
                                            const RegistrationOptions& options, const ProgressCallback& progress,
                                            RegistrationResult& result) {
  const PreparedScan& prepared = result.scan;
  auto stage_start = Clock::now();
  result.scan_extremities = scanExtremities(prepared, options.extremities);
  const Extremities& found = result.scan_extremities->extremities;
  result.stages.push_back({"landmarks", secondsSince(stage_start),
                           "head, hands, feet at working vertices " + std::to_string(found.head) + ", " +
                               std::to_string(found.hands[0]) + ", " + std::to_string(found.hands[1]) + ", " +
                               std::to_string(found.feet[0]) + ", " + std::to_string(found.feet[1])});

  stage_start = Clock::now();
  result.spectral = spectralStage(model_template, prepared, found, options.spectral, progress);
  result.stages.push_back({"spectral", secondsSince(stage_start), result.spectral->oneLine()});

  stage_start = Clock::now();
  std::vector<int> reliable;
  for (Eigen::Index v = 0; v < result.spectral->template_to_scan.size(); ++v) {
    if (result.spectral->template_to_scan[v] >= 0) reliable.push_back(static_cast<int>(v));
  }
  const std::size_t stride = std::max<std::size_t>(1, reliable.size() / std::max(1, options.max_map_correspondences));
  std::map<int, Eigen::Vector3d> correspondences;
  for (std::size_t k = 0; k < reliable.size(); k += stride) {
    const int v = reliable[k];
    correspondences[v] = prepared.mesh.vertices.row(result.spectral->template_to_scan[v]).transpose();
  }
  if (correspondences.size() < kMinimumCorrespondences) {
    result.stages.push_back({"correspondence fit", secondsSince(stage_start),
                             std::to_string(correspondences.size()) +
                                 " reliable map correspondences: too few to place the body; the map is not a start"});
    return std::nullopt;
  }
  FitOptions correspondence_fit = options.correspondence_fit;
  correspondence_fit.num_threads = options.num_threads;
  result.correspondence_fit = fitToCorrespondences(model_template.model(), prepared, correspondences,
                                                   correspondence_fit, stageProgress(progress, "correspondence fit"));
  result.stages.push_back(
      {"correspondence fit", secondsSince(stage_start),
       std::to_string(correspondences.size()) + " map correspondences; " + std::to_string(reliable.size()) + " of " +
           std::to_string(result.spectral->template_to_scan.size()) + " template vertices reliable"});
  return result.correspondence_fit->parameters;
}

// Given landmarks: the fit to them (4a) as the only start.
BodyParameters landmarkStart(const BodyModel& model, const RegistrationOptions& options,
                             const ProgressCallback& progress, RegistrationResult& result) {
  const auto stage_start = Clock::now();
  std::map<int, Eigen::Vector3d> landmarks;
  for (const auto& [vertex, position] : options.landmarks) landmarks[vertex] = result.scan.scale * position;
  FitOptions landmark_fit = options.correspondence_fit;
  landmark_fit.num_threads = options.num_threads;
  landmark_fit.landmarks = options.chamfer_fit.landmarks;
  result.correspondence_fit =
      fitToCorrespondences(model, result.scan, landmarks, landmark_fit, stageProgress(progress, "landmark fit"));
  result.stages.push_back(
      {"landmark fit", secondsSince(stage_start), std::to_string(landmarks.size()) + " given landmarks"});
  return result.correspondence_fit->parameters;
}

// One start taken through the chamfer fit, refinement and the self-check.
struct Registered {
  std::string start;
  FitResult fit;
  std::optional<NonrigidResult> refinement;
  TriangleMesh registered;  // metres, the preprocessed scan's frame
  double score = 0.0;       // fitScore of the fit
  SelfCheck check;
  double fit_seconds = 0.0, refine_seconds = 0.0, check_seconds = 0.0;
};

class Finisher {
 public:
  Finisher(const BodyModel& model, const RegistrationOptions& options, const PreparedScan& prepared,
           const ProgressCallback& progress)
      : model_(model),
        options_(options),
        prepared_(prepared),
        progress_(progress),
        fitter_(model, chamferOptions(options)),
        sample_(prepared.mesh, options.hypothesis.score_points) {
    input_.points = prepared.mesh.vertices;
    input_.normals = prepared.mesh.normals;
    for (const auto& [vertex, position] : options.landmarks) input_.landmarks[vertex] = prepared.scale * position;
  }

  // The chamfer fit from `start` (the fitter's own alignment when absent), scored.
  Registered fit(const std::string& name, const std::optional<BodyParameters>& start) const {
    return fitWith(fitter_, name, start, stageProgress(progress_, "chamfer fit"));
  }

  // The chamfer fits of `starts`, in their order, as many at once as the registration has
  // threads (each on its share of them). A fit does not depend on its thread count
  // (fitter.cpp), so the results are those of fitting one after another. Progress reports
  // the mean fraction of the fits, one call at a time.
  std::vector<Registered> fitAll(const std::vector<StartHypothesis>& starts) const {
    const int count = static_cast<int>(starts.size());
    const int at_once = std::min(count, options_.num_threads);
    std::vector<Registered> fitted(count);
    if (at_once <= 1) {
      for (int s = 0; s < count; ++s) fitted[s] = fit(starts[s].name, starts[s].coarse);
      return fitted;
    }
    FitOptions shared = chamferOptions(options_);
    shared.num_threads = options_.num_threads / at_once;
    const Fitter fitter(model_, shared);
    std::mutex progress_mutex;
    std::vector<double> fractions(count, 0.0);
    const std::string stage =
        "chamfer fit: " + std::to_string(count) + " starts, " + std::to_string(at_once) + " at once";
    parallelForClaimingChunks(
        count, 1,
        [&](int, int begin, int end) {
          for (int s = begin; s < end; ++s) {
            const auto report = [&, s](double fraction) {
              const std::lock_guard<std::mutex> lock(progress_mutex);
              fractions[s] = std::max(fractions[s], fraction);
              progress_(stage, std::accumulate(fractions.begin(), fractions.end(), 0.0) / count);
            };
            ProgressCallback progress;
            if (progress_) progress = [&report](const std::string&, double fraction) { report(fraction); };
            fitted[s] = fitWith(fitter, starts[s].name, starts[s].coarse, progress);
            if (progress_) report(1.0);  // a fit that converges early skips its last rounds
          }
        },
        at_once);
    return fitted;
  }

  // Refinement (step 5) and the self-check (step 6) of a fitted candidate.
  void finish(Registered& candidate) const {
    auto stage_start = Clock::now();
    candidate.registered = candidate.fit.mesh;
    if (options_.refine) {
      if (options_.subdivision_levels > 0) {
        candidate.registered = loopSubdivide(candidate.registered, options_.subdivision_levels);
      }
      PointCloud cloud;
      cloud.points = prepared_.mesh.vertices;
      cloud.normals = prepared_.mesh.normals;
      NonrigidOptions refinement = options_.refinement;
      refinement.num_threads = options_.num_threads;
      candidate.refinement =
          refineNonrigid(candidate.registered, cloud, refinement, stageProgress(progress_, "refine"));
      candidate.registered = candidate.refinement->mesh;
    }
    candidate.refine_seconds = secondsSince(stage_start);
    stage_start = Clock::now();
    candidate.check =
        checkRegistration(model_, prepared_.mesh, candidate.registered, candidate.fit.parameters, options_.self_check);
    candidate.check_seconds = secondsSince(stage_start);
  }

 private:
  Registered fitWith(const Fitter& fitter, const std::string& name, const std::optional<BodyParameters>& start,
                     const ProgressCallback& progress) const {
    const auto stage_start = Clock::now();
    Registered candidate;
    candidate.start = name;
    FitInput input = input_;
    input.initial = start;
    candidate.fit = fitter.fit(input, progress);
    candidate.score = fitScore(sample_, candidate.fit.mesh, options_.hypothesis.score);
    candidate.fit_seconds = secondsSince(stage_start);
    return candidate;
  }

  static FitOptions chamferOptions(const RegistrationOptions& options) {
    FitOptions chamfer = options.chamfer_fit;
    chamfer.num_threads = options.num_threads;
    return chamfer;
  }

  const BodyModel& model_;
  const RegistrationOptions& options_;
  const PreparedScan& prepared_;
  const ProgressCallback& progress_;
  const Fitter fitter_;
  const ScoreSample sample_;
  FitInput input_;
};

// A result of a better status, or of the same status and a lower score.
bool better(const Registered& a, const Registered& b) {
  if (a.check.status != b.check.status) return a.check.status < b.check.status;
  return a.score < b.score;
}

std::string fitDetail(const Registered& candidate) {
  return "start: " + candidate.start + "; score " + fixed(candidate.score, 3) + "; mean scan distance " +
         fixed(1000 * candidate.fit.residual_distances.mean(), 2) + " mm";
}

void recordFinish(const Registered& candidate, const RegistrationOptions& options, const std::string& suffix,
                  RegistrationResult& result) {
  if (candidate.refinement) {
    std::string detail = std::to_string(candidate.refinement->rounds.size()) + " rounds, mean scan distance " +
                         fixed(1000 * candidate.refinement->final_mean_scan_to_model_distance, 2) + " mm";
    if (options.subdivision_levels > 0) {
      detail += ", " + std::to_string(options.subdivision_levels) + " Loop subdivision(s)";
    }
    result.stages.push_back({"refine" + suffix, candidate.refine_seconds, detail});
  }
  result.stages.push_back({"self-check" + suffix, candidate.check_seconds, candidate.check.oneLine()});
}

// The starts of the chamfer fit: ranked hypotheses, or a single start (given, or the only
// one when the hypotheses are off; absent: the fitter's own alignment of the rest pose).
struct Starts {
  std::optional<BodyParameters> single;
  std::string single_name;
};

// The spectral start, or nothing when the scan is partial or the map fails and the
// hypotheses can stand in (the stage notes say why); throws when nothing could.
std::optional<StartHypothesis> spectralHypothesis(const RegistrationTemplate& model_template,
                                                  const RegistrationOptions& options, const ProgressCallback& progress,
                                                  RegistrationResult& result) {
  if (result.partial.partial) {
    result.stages.push_back({"spectral", 0.0, "skipped: the scan is partial, and the map needs a whole surface"});
    if (!options.hypotheses) {
      throw Error(
          "a partial scan has no spectral start and the start hypotheses are off; leave the hypotheses on, "
          "or give --landmarks, --initial or --init alignment");
    }
    return std::nullopt;
  }
  std::optional<BodyParameters> spectral;
  try {
    spectral = spectralStart(model_template, options, progress, result);
  } catch (const Error& error) {
    if (!options.hypotheses) {
      throw Error(std::string("the spectral stage could not map this scan (") + error.what() +
                  "); if the scan shows only part of a body give --partial, else try --init alignment, "
                  "--landmarks or --initial");
    }
    result.stages.push_back(
        {"spectral", 0.0, std::string("failed, so the canonical poses are the only starts: ") + error.what()});
    return std::nullopt;
  }
  if (!spectral && !options.hypotheses) {
    throw Error(
        "the spectral map found too few reliable correspondences on this scan to place the body; if "
        "the scan shows only part of a body give --partial, else leave the start hypotheses on, or give "
        "--landmarks or --initial");
  }
  if (!spectral) return std::nullopt;
  return StartHypothesis{"spectral", *spectral, {}, 0.0};
}

// The given start, or the hypotheses coarse-fitted and ranked into result.hypotheses.
Starts chooseStarts(const RegistrationTemplate& model_template, const RegistrationOptions& options,
                    const RegistrationOptions& used, const ProgressCallback& progress, RegistrationResult& result) {
  const BodyModel& model = model_template.model();
  if (options.initial_fit) return {options.initial_fit, "initial fit"};
  if (!options.landmarks.empty()) return {landmarkStart(model, used, progress, result), "landmarks"};
  const bool spectral_stage = options.initialisation == Initialisation::Spectral;
  if (!options.hypotheses) {
    std::optional<StartHypothesis> spectral;
    if (spectral_stage) spectral = spectralHypothesis(model_template, options, progress, result);
    if (!spectral) return {std::nullopt, "alignment"};
    return {spectral->start, spectral->name};
  }
  const auto stage_start = Clock::now();
  // Work items, each on one thread, taken by the threads in turn: the spectral start found
  // and coarse-fitted (while the spectral stage runs, the other threads place and
  // coarse-fit canonical poses), then each canonical pose placed and coarse-fitted. Nothing
  // depends on the thread count, so the ranking is the one of doing them in turn.
  const std::vector<CanonicalPose> poses = canonicalPoses(model);
  const int first_pose = spectral_stage ? 1 : 0;
  std::vector<std::vector<StartHypothesis>> ranked(first_pose + poses.size());
  RegistrationOptions one_thread = options;
  one_thread.num_threads = 1;
  FitOptions coarse = used.chamfer_fit;
  coarse.num_threads = 1;
  double spectral_seconds = 0.0;
  parallelForClaimingChunks(
      static_cast<int>(ranked.size()), 1,
      [&](int, int begin, int end) {
        for (int item = begin; item < end; ++item) {
          std::vector<StartHypothesis> starts;
          if (item < first_pose) {
            const auto spectral_start = Clock::now();
            std::optional<StartHypothesis> spectral = spectralHypothesis(model_template, one_thread, progress, result);
            spectral_seconds = secondsSince(spectral_start);
            if (spectral) starts.push_back(std::move(*spectral));
          } else {
            starts = placedPose(model, result.scan.mesh, poses[item - first_pose], used.hypothesis);
          }
          if (!starts.empty()) ranked[item] = rankStarts(model, result.scan.mesh, starts, coarse, used.hypothesis);
        }
      },
      options.num_threads);
  for (const std::vector<StartHypothesis>& item : ranked) {
    result.hypotheses.insert(result.hypotheses.end(), item.begin(), item.end());
  }
  sortByScore(result.hypotheses);  // equal scores keep the items' order (the spectral start first)
  const bool beside_spectral = spectral_stage && options.num_threads > 1;
  std::string detail = std::to_string(result.hypotheses.size()) + " starts coarse-fitted" +
                       (beside_spectral ? " (at once with the spectral stage)" : "") + "; best:";
  for (std::size_t h = 0; h < std::min<std::size_t>(4, result.hypotheses.size()); ++h) {
    detail += (h == 0 ? " " : ", ") + result.hypotheses[h].name + " " + fixed(result.hypotheses[h].score, 3);
  }
  result.stages.push_back(
      {"hypotheses", secondsSince(stage_start) - (beside_spectral ? 0.0 : spectral_seconds), detail});
  return {};
}

// The first full_fits of `ranked` whose coarse scores are within full_fit_margin of the first's.
std::vector<StartHypothesis> bestStarts(const std::vector<StartHypothesis>& ranked,
                                        const RegistrationOptions& options) {
  std::vector<StartHypothesis> best;
  for (std::size_t h = 0; h < std::min<std::size_t>(options.full_fits, ranked.size()); ++h) {
    if (h > 0 && ranked[h].score > ranked[0].score + options.full_fit_margin) break;
    best.push_back(ranked[h]);
  }
  return best;
}

// The chamfer fits of the best hypotheses (bestStarts), or of the single start.
std::vector<Registered> chamferFits(const Finisher& finisher, const RegistrationOptions& options, const Starts& starts,
                                    const RegistrationResult& result) {
  std::vector<Registered> fitted;
  if (result.hypotheses.empty()) {
    fitted.push_back(finisher.fit(starts.single_name, starts.single));
    return fitted;
  }
  return finisher.fitAll(bestStarts(result.hypotheses, options));
}

// The fit of the lowest score among `fitted`, noted in the stages.
Registered lowestScore(std::vector<Registered> fitted, double seconds, RegistrationResult& result) {
  std::size_t best = 0;
  std::string detail;
  for (std::size_t f = 0; f < fitted.size(); ++f) {
    if (fitted[f].score < fitted[best].score) best = f;
    detail += (f == 0 ? "" : "; ") + fitDetail(fitted[f]);
  }
  result.stages.push_back({"chamfer fit", seconds, detail + "; kept " + fitted[best].start});
  return std::move(fitted[best]);
}

// Not ok: the hypotheses from `next` on, up to retry_fits of them, fitted at once, then
// refined and checked in order until one is ok; the best result is kept in `chosen`.
void retryHypotheses(const Finisher& finishing, const RegistrationOptions& options, std::size_t next,
                     Registered& chosen, RegistrationResult& result) {
  if (chosen.check.status == RegistrationStatus::Ok || next >= result.hypotheses.size()) return;
  const std::size_t count = std::min<std::size_t>(options.retry_fits, result.hypotheses.size() - next);
  const auto first = result.hypotheses.begin() + static_cast<std::ptrdiff_t>(next);
  std::vector<Registered> fitted = finishing.fitAll({first, first + static_cast<std::ptrdiff_t>(count)});
  for (std::size_t retry = 0; retry < count && chosen.check.status != RegistrationStatus::Ok; ++retry) {
    Registered& candidate = fitted[retry];
    finishing.finish(candidate);
    const std::string suffix = " (retry " + std::to_string(retry + 1) + ")";
    result.stages.push_back({"chamfer fit" + suffix, candidate.fit_seconds, fitDetail(candidate)});
    recordFinish(candidate, options, suffix, result);
    if (better(candidate, chosen)) chosen = std::move(candidate);
  }
}

// Not ok on a whole scan: the chosen result's limb candidates (limb_search.h) coarse-fitted
// and ranked like the hypotheses; the best (bestStarts) are fitted at once, refined and
// checked, and kept in `chosen` when better.
void searchChosenLimbs(const BodyModel& model, const Finisher& finishing, const RegistrationOptions& options,
                       const RegistrationOptions& used, const PreparedScan& prepared, Registered& chosen,
                       RegistrationResult& result) {
  if (!options.limb_search || chosen.check.status == RegistrationStatus::Ok || result.partial.partial) return;
  const auto stage_start = Clock::now();
  std::vector<StartHypothesis> starts;
  LimbSearchOptions search = options.limb_search_options;
  search.num_threads = options.num_threads;
  for (LimbCandidate& candidate : limbCandidates(model, prepared.mesh.vertices, chosen.fit.parameters, search)) {
    starts.push_back(
        {chosen.start + ", " + candidate.limb + " " + candidate.change, std::move(candidate.parameters), {}, 0.0});
  }
  if (starts.empty()) return;
  FitOptions coarse = used.chamfer_fit;
  coarse.num_threads = options.num_threads;
  const std::vector<StartHypothesis> ranked = rankStarts(model, prepared.mesh, starts, coarse, used.hypothesis);
  result.stages.push_back({"limb search", secondsSince(stage_start),
                           std::to_string(ranked.size()) + " limb starts coarse-fitted; best: " + ranked[0].name + " " +
                               fixed(ranked[0].score, 3)});
  for (Registered& candidate : finishing.fitAll(bestStarts(ranked, options))) {
    finishing.finish(candidate);
    result.stages.push_back({"chamfer fit (limb search)", candidate.fit_seconds, fitDetail(candidate)});
    recordFinish(candidate, options, " (limb search)", result);
    if (better(candidate, chosen)) chosen = std::move(candidate);
  }
}

}  // namespace

void validateRegistrationOptions(const RegistrationOptions& options) {
  if (options.subdivision_levels < 0 || options.subdivision_levels > 2) {
    throw Error("subdivision_levels must be 0, 1 or 2 (got " + std::to_string(options.subdivision_levels) + ")");
  }
  if (options.full_fits < 1 || options.retry_fits < 0) {
    throw Error("full_fits must be >= 1 and retry_fits >= 0 (got " + std::to_string(options.full_fits) + " and " +
                std::to_string(options.retry_fits) + ")");
  }
  option_checks::requireAtLeast("RegistrationOptions", "max_map_correspondences", options.max_map_correspondences, 1);
  option_checks::requireNonNegative("RegistrationOptions", "full_fit_margin", options.full_fit_margin);
  option_checks::requireAtLeast("RegistrationOptions", "num_threads", options.num_threads, 1);
  validatePreprocessOptions(options.preprocess);
  validatePartialDetectionOptions(options.partial_detection);
  validateSelfCheckOptions(options.self_check);
  if (options.initialisation == Initialisation::Spectral) {
    validateExtremityOptions(options.extremities);
    validateSpectralInitialisationOptions(options.spectral);
  }
  if (options.hypotheses) validateHypothesisOptions(options.hypothesis);
  if (options.limb_search) validateLimbSearchOptions(options.limb_search_options);
  if (options.refine) {
    NonrigidOptions refinement = options.refinement;
    refinement.num_threads = options.num_threads;  // as the finishing refinement runs it
    validateNonrigidOptions(refinement);
  }
}

RegistrationResult registerScan(const RegistrationTemplate& model_template, const TriangleMesh& scan,
                                const RegistrationOptions& options, const ProgressCallback& progress) {
  const auto start = Clock::now();
  const BodyModel& model = model_template.model();
  validateRegistrationOptions(options);
  RegistrationResult result;

  auto stage_start = Clock::now();
  result.scan = preprocessScan(scan, model_template.mesh(), options.preprocess, progress);  // names its own stages
  std::string preprocess_detail = result.scan.summary.oneLine();
  if (preprocess_detail.rfind("preprocess: ", 0) == 0) preprocess_detail.erase(0, 12);
  result.stages.push_back({"preprocess", secondsSince(stage_start), preprocess_detail});
  const PreparedScan& prepared = result.scan;
  result.partial = partialBeforeFit(prepared, options.partial, options.partial_detection);
  result.stages.push_back({"coverage", 0.0, result.partial.reason});
  const RegistrationOptions partial_options = partialRegistrationOptions(options);
  const RegistrationOptions& used = result.partial.partial ? partial_options : options;
  const Finisher finisher(model, used, prepared, progress);

  const Starts starts = chooseStarts(model_template, options, used, progress, result);
  stage_start = Clock::now();
  std::vector<Registered> fitted = chamferFits(finisher, options, starts, result);
  const std::size_t num_fitted = fitted.size();
  Registered chosen = lowestScore(std::move(fitted), secondsSince(stage_start), result);
  finisher.finish(chosen);
  recordFinish(chosen, options, "", result);

  // A crop: found partial by its first self-check, refined and checked again as partial.
  std::optional<Finisher> partial_finisher;
  if (options.partial == PartialMode::Auto && !result.partial.partial) {
    PartialScan found = partialAfterFit(chosen.check, options.self_check, result.partial.normal_mean);
    if (found.partial) {
      result.partial = std::move(found);
      result.stages.push_back({"coverage", 0.0, result.partial.reason});
      partial_finisher.emplace(model, partial_options, prepared, progress);
      partial_finisher->finish(chosen);
      recordFinish(chosen, partial_options, " (partial)", result);
    }
  }
  retryHypotheses(partial_finisher ? *partial_finisher : finisher, options, num_fitted, chosen, result);
  searchChosenLimbs(model, finisher, options, used, prepared, chosen, result);  // whole scans only

  result.chosen_start = chosen.start;
  result.fit = std::move(chosen.fit);
  result.refinement = std::move(chosen.refinement);
  result.check = std::move(chosen.check);
  result.score = chosen.score;
  result.parameters = result.fit.parameters;

  // Back to the input's coordinates; distances of every input point.
  const double to_input = 1.0 / prepared.scale;
  result.fitted = scaled(result.fit.mesh, to_input);
  result.registered = scaled(chosen.registered, to_input);
  Points kept(prepared.source_index.size(), 3);
  for (Eigen::Index i = 0; i < kept.rows(); ++i) kept.row(i) = scan.vertices.row(prepared.source_index[i]);
  result.fitted_distances = distanceStatistics(distancesToSurface(result.fitted, kept));
  result.registered_distances = distanceStatistics(distancesToSurface(result.registered, kept));
  result.registered_distances_all_input = distanceStatistics(distancesToSurface(result.registered, scan.vertices));
  result.set_aside_points = static_cast<int>(scan.vertices.rows() - kept.rows());
  result.seconds = secondsSince(start);
  return result;
}

}  // namespace humanfit
