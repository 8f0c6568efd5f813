#include "humanfit/registration/registration.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <iomanip>
#include <numeric>
#include <sstream>

#include "humanfit/bodymodel/body_transform.h"
#include "humanfit/core/closest_point.h"
#include "humanfit/core/error.h"
#include "humanfit/registration/loop_subdivision.h"

namespace humanfit {
namespace {

using Clock = std::chrono::steady_clock;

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
  options.stages = {{"rigid", false, false, 8, 4, 1.0, 1.0, 3000},
                    {"pose", true, false, 20, 5, 1.0, 1.0, 3000},
                    {"pose+shape", true, true, 15, 5, 1.0, 1.0, 3000}};
  options.landmarks = {1.0, "cauchy", 0.03, false};
  options.scan_to_model.weight = 0.3;
  options.model_to_scan.weight = 0.03;
  return options;
}

DistanceStatistics distanceStatistics(const Eigen::VectorXd& distances) {
  DistanceStatistics statistics;
  statistics.count = static_cast<int>(distances.size());
  if (distances.size() == 0) return statistics;
  std::vector<double> sorted(distances.data(), distances.data() + distances.size());
  std::sort(sorted.begin(), sorted.end());
  statistics.mean = distances.mean();
  statistics.median = sorted[sorted.size() / 2];
  statistics.p95 = sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(0.95 * sorted.size()))];
  statistics.max = sorted.back();
  return statistics;
}

RegistrationTemplate::RegistrationTemplate(const BodyModel& model, const SpectralInitialisationOptions& spectral,
                                           const ExtremityOptions& extremity_options)
    : model_(model), mesh_(templateMesh(model)) {
  const auto start = Clock::now();
  validateBodyModel(model);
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
    out << std::setprecision(1) << std::setw(7) << stage.seconds << " s  " << stage.name << ": " << stage.detail << "\n";
  }
  out << std::setprecision(2) << "scan to fitted mesh: mean " << fitted_distances.mean * scan.scale * 1000
      << " mm, scan to registered mesh: mean " << registered_distances.mean * scan.scale * 1000 << " mm, 95% "
      << registered_distances.p95 * scan.scale * 1000 << " mm (" << std::setprecision(1) << seconds << " s)\n";
  return out.str();
}

ExtremityResult scanExtremities(const PreparedScan& prepared, const ExtremityOptions& options) {
  return findExtremitiesWithDetails(prepared.working, options);
}

SpectralCorrespondences spectralStage(const RegistrationTemplate& model_template, const PreparedScan& prepared,
                                      const Extremities& scan_extremities,
                                      const SpectralInitialisationOptions& options, const ProgressCallback& progress) {
  // A mesh scan's working shape is a decimated mesh; a point cloud's a subsampled cloud.
  SpectralShape scan_shape = prepared.working.numFaces() > 0
                                 ? SpectralShape(prepared.working)
                                 : SpectralShape::fromPointCloud(PointCloud{prepared.working.vertices,
                                                                            prepared.working.normals, {}, {}});
  const Extremities& ordered = model_template.extremities();
  const ExtremityVertices template_landmarks = {ordered.head, ordered.hands[0], ordered.hands[1], ordered.feet[0],
                                                ordered.feet[1]};
  const ExtremityVertices scan_landmarks = {scan_extremities.head, scan_extremities.hands[0],
                                            scan_extremities.hands[1], scan_extremities.feet[0],
                                            scan_extremities.feet[1]};
  SpectralCorrespondences result =
      spectralCorrespondences(model_template.triples(), model_template.spectralShape(), scan_shape,
                              prepared.working.normals, template_landmarks, scan_landmarks, options, progress);
  for (Eigen::Index v = 0; v < result.template_to_scan.size(); ++v) {
    if (result.template_to_scan[v] >= 0) result.template_to_scan[v] = prepared.working_to_mesh[result.template_to_scan[v]];
  }
  for (int& landmark : result.scan_landmarks) landmark = prepared.working_to_mesh[landmark];
  return result;
}

FitResult fitToCorrespondences(const BodyModel& model, const PreparedScan& prepared,
                               const std::map<int, Eigen::Vector3d>& correspondences, const FitOptions& options,
                               const ProgressCallback& progress) {
  if (correspondences.size() < 3) {
    throw Error("fitToCorrespondences: " + std::to_string(correspondences.size()) +
                " correspondences; at least 3 are needed to place the body");
  }
  Points from(static_cast<Eigen::Index>(correspondences.size()), 3), to(from.rows(), 3);
  Eigen::Index row = 0;
  for (const auto& [vertex, position] : correspondences) {
    if (vertex < 0 || vertex >= model.numVertices()) {
      throw Error("fitToCorrespondences: model vertex " + std::to_string(vertex) + " is outside 0.." +
                  std::to_string(model.numVertices() - 1));
    }
    from.row(row) = model.template_vertices.row(vertex);
    to.row(row++) = position.transpose();
  }
  Eigen::Matrix4d transform = rigidFit(from, to);
  if (from.rows() >= 10) {  // once more without the worst 20% of the pairs
    const Points moved = ((from * transform.topLeftCorner<3, 3>().transpose()).rowwise() +
                          transform.topRightCorner<3, 1>().transpose());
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

RegistrationResult registerScan(const RegistrationTemplate& model_template, const TriangleMesh& scan,
                                const RegistrationOptions& options, const ProgressCallback& progress) {
  const auto start = Clock::now();
  const BodyModel& model = model_template.model();
  if (options.subdivision_levels < 0 || options.subdivision_levels > 2) {
    throw Error("subdivision_levels must be 0, 1 or 2 (got " + std::to_string(options.subdivision_levels) + ")");
  }
  RegistrationResult result;

  auto stage_start = Clock::now();
  result.scan = preprocessScan(scan, model_template.mesh(), options.preprocess, progress);  // names its own stages
  std::string preprocess_detail = result.scan.summary.oneLine();
  if (preprocess_detail.rfind("preprocess: ", 0) == 0) preprocess_detail.erase(0, 12);
  result.stages.push_back({"preprocess", secondsSince(stage_start), preprocess_detail});
  const PreparedScan& prepared = result.scan;

  FitOptions chamfer = options.chamfer_fit;
  chamfer.num_threads = options.num_threads;
  std::optional<BodyParameters> start_parameters = options.initial_fit;
  if (!start_parameters && !options.landmarks.empty()) {
    stage_start = Clock::now();
    std::map<int, Eigen::Vector3d> landmarks;
    for (const auto& [vertex, position] : options.landmarks) landmarks[vertex] = prepared.scale * position;
    FitOptions landmark_fit = options.correspondence_fit;
    landmark_fit.num_threads = options.num_threads;
    landmark_fit.landmarks = chamfer.landmarks;
    result.correspondence_fit = fitToCorrespondences(model, prepared, landmarks, landmark_fit,
                                                     stageProgress(progress, "landmark fit"));
    start_parameters = result.correspondence_fit->parameters;
    result.stages.push_back({"landmark fit", secondsSince(stage_start),
                             std::to_string(landmarks.size()) + " given landmarks"});
  } else if (!start_parameters && options.initialisation == Initialisation::Spectral) {
    stage_start = Clock::now();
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
    FitOptions correspondence_fit = options.correspondence_fit;
    correspondence_fit.num_threads = options.num_threads;
    result.correspondence_fit = fitToCorrespondences(model, prepared, correspondences, correspondence_fit,
                                                     stageProgress(progress, "correspondence fit"));
    start_parameters = result.correspondence_fit->parameters;
    result.stages.push_back({"correspondence fit", secondsSince(stage_start),
                             std::to_string(correspondences.size()) + " map correspondences; " +
                                 std::to_string(reliable.size()) + " of " +
                                 std::to_string(result.spectral->template_to_scan.size()) + " template vertices reliable"});
  }

  stage_start = Clock::now();
  FitInput input;
  input.points = prepared.mesh.vertices;
  input.normals = prepared.mesh.normals;
  input.initial = start_parameters;
  for (const auto& [vertex, position] : options.landmarks) input.landmarks[vertex] = prepared.scale * position;
  const Fitter chamfer_fitter(model, chamfer);
  result.fit = chamfer_fitter.fit(input, stageProgress(progress, "chamfer fit"));
  result.chosen_start = options.initial_fit            ? "initial fit"
                        : !options.landmarks.empty()   ? "landmarks"
                        : result.spectral              ? "spectral"
                                                       : "alignment";
  std::ostringstream fit_detail;
  fit_detail << std::fixed << std::setprecision(2);
  const bool weak_map = result.spectral && result.spectral->symmetry.whole_body_after < options.min_map_orientation;
  if (result.spectral && (options.race_alignment || weak_map)) {
    // Race the map's start against the fitter's own alignment of the rest pose.
    input.initial.reset();
    result.alignment_fit = chamfer_fitter.fit(input, stageProgress(progress, "alignment fit"));
    const double spectral_cost = result.fit.stages.back().final_cost;
    const double alignment_cost = result.alignment_fit->stages.back().final_cost;
    fit_detail << (weak_map ? "weak map" : "map") << " (orientation " << result.spectral->symmetry.whole_body_after
               << "): final cost from the map " << spectral_cost << ", from the alignment " << alignment_cost << "; ";
    if (alignment_cost < spectral_cost) {
      std::swap(result.fit, *result.alignment_fit);
      result.chosen_start = "alignment";
    }
  }
  result.parameters = result.fit.parameters;
  fit_detail << "start: " << result.chosen_start << "; mean scan distance " << 1000 * result.fit.residual_distances.mean()
             << " mm";
  result.stages.push_back({"chamfer fit", secondsSince(stage_start), fit_detail.str()});

  TriangleMesh registered = result.fit.mesh;
  if (options.refine) {
    stage_start = Clock::now();
    if (options.subdivision_levels > 0) registered = loopSubdivide(registered, options.subdivision_levels);
    PointCloud cloud;
    cloud.points = prepared.mesh.vertices;
    cloud.normals = prepared.mesh.normals;
    NonrigidOptions refinement = options.refinement;
    refinement.num_threads = options.num_threads;
    result.refinement = refineNonrigid(registered, cloud, refinement, stageProgress(progress, "refine"));
    registered = result.refinement->mesh;
    std::ostringstream detail;
    detail << std::fixed << std::setprecision(2) << result.refinement->rounds.size() << " rounds, mean scan distance "
           << 1000 * result.refinement->final_mean_scan_to_model_distance << " mm";
    if (options.subdivision_levels > 0) detail << ", " << options.subdivision_levels << " Loop subdivision(s)";
    result.stages.push_back({"refine", secondsSince(stage_start), detail.str()});
  }

  // Back to the input's coordinates; distances of every input point.
  const double to_input = 1.0 / prepared.scale;
  result.fitted = scaled(result.fit.mesh, to_input);
  result.registered = scaled(registered, to_input);
  result.fitted_distances = distanceStatistics(distancesToSurface(result.fitted, scan.vertices));
  result.registered_distances = distanceStatistics(distancesToSurface(result.registered, scan.vertices));
  result.seconds = secondsSince(start);
  return result;
}

}  // namespace humanfit
