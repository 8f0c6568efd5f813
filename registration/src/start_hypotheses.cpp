// Starts, their coarse fits and the one score (start_hypotheses.h).
#include "humanfit/registration/start_hypotheses.h"

#include <algorithm>
#include <cmath>

#include "humanfit/core/closest_point.h"
#include "humanfit/core/error.h"
#include "humanfit/core/mesh_normals.h"
#include "humanfit/core/parallel_for.h"
#include "humanfit/fitting/initial_alignment.h"
#include "geman_mcclure.h"

namespace humanfit {
namespace {

Points checkedSample(const TriangleMesh& scan, int max_points) {
  if (scan.numVertices() == 0) throw Error("fit score: the scan has no points");
  if (max_points < 1) throw Error("fit score: max_points must be >= 1");
  return evenlyStridedRows(scan.vertices, max_points);
}

}  // namespace

ScoreSample::ScoreSample(const TriangleMesh& scan, int max_points)
    : points_(checkedSample(scan, max_points)),
      normals_(scan.hasNormals() ? evenlyStridedRows(scan.normals, max_points) : Points()),
      all_normals_(scan.hasNormals() ? scan.normals : Points()),
      tree_(scan.vertices) {}

// Partial scans: a body vertex counts when its nearest scan point is within reach and
// faces its way (a scan normal less than 90 degrees from the vertex normal).
bool couldHaveBeenSeen(double squared_distance, const Eigen::RowVector3d& normal, int nearest, const ScoreSample& scan,
                       const FitScoreOptions& options) {
  if (squared_distance > options.partial_reach * options.partial_reach) return false;
  return scan.allNormals().rows() == 0 || normal.dot(scan.allNormals().row(nearest)) > 0.0;
}

double fitScore(const ScoreSample& scan, const TriangleMesh& body, const FitScoreOptions& options) {
  const MeshClosestPoint surface(body);
  std::vector<SurfacePoint> closest;
  surface.closestAll(scan.points(), closest);
  const bool with_normals = scan.normals().rows() == scan.points().rows();
  const Points face_normals = with_normals ? faceNormals(body.vertices, body.faces) : Points();
  const double min_cosine = std::cos(options.max_normal_angle_degrees * M_PI / 180.0);
  double scan_side = 0.0;
  for (Eigen::Index i = 0; i < scan.points().rows(); ++i) {
    const SurfacePoint& hit = closest[static_cast<std::size_t>(i)];
    if (with_normals && face_normals.row(hit.face).dot(scan.normals().row(i)) < min_cosine) {
      scan_side += 1.0;
    } else {
      scan_side += gemanMcClure(hit.squared_distance, options.sigma);
    }
  }
  const Points body_sample = evenlyStridedRows(body.vertices, options.max_body_vertices);
  const Points body_normals =
      options.partial ? evenlyStridedRows(vertexNormals(body.vertices, body.faces), options.max_body_vertices)
                      : Points();
  double body_side = 0.0;
  int counted = 0;
  const bool planes = scan.allNormals().rows() == scan.tree().size();
  for (Eigen::Index j = 0; j < body_sample.rows(); ++j) {
    const Eigen::Vector3d vertex = body_sample.row(j).transpose();
    double squared = 0.0;
    const int nearest = scan.tree().nearest(vertex, &squared);
    if (options.partial && !couldHaveBeenSeen(squared, body_normals.row(j), nearest, scan, options)) continue;
    ++counted;
    if (planes && squared < options.plane_radius * options.plane_radius) {
      const double along_normal =
          (vertex - scan.tree().points().row(nearest).transpose()).dot(scan.allNormals().row(nearest).transpose());
      squared = along_normal * along_normal;
    }
    body_side += gemanMcClure(squared, options.sigma);
  }
  return scan_side / scan.points().rows() + (counted > 0 ? body_side / counted : 0.0);
}

std::vector<FitStageOptions> defaultCoarseStages() {
  FitStageOptions rigid;
  rigid.name = "rigid";
  rigid.iterations = 10;
  rigid.refresh_every = 2;
  rigid.max_points = 1000;
  FitStageOptions pose;
  pose.name = "pose";
  pose.fit_pose = true;
  pose.iterations = 20;
  pose.refresh_every = 4;
  pose.prior_scale = 10.0;
  pose.final_prior_scale = 3.0;
  pose.max_points = 1000;
  return {rigid, pose};
}

std::vector<StartHypothesis> placedPose(const BodyModel& model, const TriangleMesh& scan,
                                        const CanonicalPose& canonical, const HypothesisOptions& options) {
  validateHypothesisOptions(options);
  BodyParameters posed = BodyParameters::restPose(model);
  posed.pose = canonical.pose;
  InitialAlignmentOptions alignment_options;
  alignment_options.num_rotations = options.alignment_rotations;
  alignment_options.axes_from_start = true;
  alignment_options.partial = options.score.partial;
  alignment_options.up = options.up;
  const InitialAlignment alignment =
      alignBodyToScan(model, scan.vertices, posed, alignment_options, options.score.partial ? scan.normals : Points());
  if (canonical.name == "standing" && (alignment.height_ratio > 3.0 || alignment.height_ratio < 1.0 / 3.0)) {
    throw Error("the scan is " + std::to_string(alignment.height_ratio) +
                " times as tall as the model; give the scan in metres or let preprocessing scale it");
  }
  std::vector<StartHypothesis> starts = {{canonical.name, alignment.parameters, {}, 0.0}};
  if (std::isfinite(alignment.reversed_score)) {
    starts.push_back({canonical.name + ", reversed", alignment.reversed, {}, 0.0});
  }
  return starts;
}

std::vector<StartHypothesis> canonicalStarts(const BodyModel& model, const TriangleMesh& scan,
                                             const HypothesisOptions& options) {
  std::vector<StartHypothesis> starts;
  for (const CanonicalPose& canonical : canonicalPoses(model)) {
    const std::vector<StartHypothesis> placed = placedPose(model, scan, canonical, options);
    starts.insert(starts.end(), placed.begin(), placed.end());
  }
  return starts;
}

void sortByScore(std::vector<StartHypothesis>& starts) {
  std::stable_sort(starts.begin(), starts.end(),
                   [](const StartHypothesis& a, const StartHypothesis& b) { return a.score < b.score; });
}

std::vector<StartHypothesis> rankStarts(const BodyModel& model, const TriangleMesh& scan,
                                        std::vector<StartHypothesis> starts, const FitOptions& fit_options,
                                        const HypothesisOptions& options) {
  validateHypothesisOptions(options);
  FitOptions coarse = fit_options;
  coarse.stages = options.coarse_stages;
  coarse.model_to_scan_max_vertices = options.coarse_model_vertices;
  coarse.num_threads = 1;
  const Fitter fitter(model, coarse);
  const ScoreSample sample(scan, options.score_points);
  FitInput input;
  input.points = evenlyStridedRows(scan.vertices, options.coarse_scan_points);
  input.normals = evenlyStridedRows(scan.normals, options.coarse_scan_points);
  // One start per thread at a time, each thread taking the next when it is done (the fits'
  // times differ).
  parallelForClaimingChunks(
      static_cast<int>(starts.size()), 1,
      [&](int, int begin, int end) {
        for (int s = begin; s < end; ++s) {
          FitInput start_input = input;
          start_input.initial = starts[s].start;
          const FitResult fitted = fitter.fit(start_input);
          starts[s].coarse = fitted.parameters;
          starts[s].score = fitScore(sample, fitted.mesh, options.score);
        }
      },
      fit_options.num_threads);
  sortByScore(starts);
  return starts;
}

}  // namespace humanfit
