#pragma once
// Starts for the model fit that do not depend on the scan being near the rest pose.
//
// A start is a named body: the spectral map's correspondence fit, or one of a few
// canonical poses of the model (standing, arms up, sitting, kneeling, squatting,
// crouching) placed on the scan by a rotation search (initial_alignment.h, the pose's own
// principal axes onto the scan's, every heading about them), facing either way. Each start gets the same short
// coarse fit (rigid, then pose, on a subsample) and is ranked by fitScore; the pipeline
// takes the best ones to the full fit (registration.h).
//
// fitScore is the one measure every comparison of fits uses: a robust two-sided distance
// energy, the mean Geman-McClure loss rho(d) = d^2 / (d^2 + sigma^2) (Geman and McClure
// 1987; in [0, 1), about d^2 / sigma^2 near the surface, near 1 far from it) of a scan
// sample's distances to the body surface (a scan point whose closest body face faces away
// from its normal counting as far), plus that of the body's vertices to the whole scan
// (to the nearest scan point's tangent plane when the scan has normals and that point is
// within plane_radius, so the spacing of a cloud's points does not count as distance;
// without normals it does, and the score of a true body rises as the scan thins). For a
// partial scan the body's side is limited to what the scan could have seen
// (FitScoreOptions::partial).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/core/mesh.h"
#include "humanfit/fitting/fitter.h"

namespace humanfit {

// The scan as fitScore sees it: an evenly strided subset of its points and normals, and
// the whole scan for the body's side.
class ScoreSample {
 public:
  // scan: points (metres) and, when present, unit normals pointing out of the body.
  // Throws humanfit::Error when the scan has no points or max_points < 1.
  explicit ScoreSample(const TriangleMesh& scan, int max_points = 3000);
  const Points& points() const { return points_; }
  const Points& normals() const { return normals_; }  // empty when the scan has none
  const Points& allNormals() const { return all_normals_; }
  const KdTree& tree() const { return tree_; }  // over every scan point

 private:
  Points points_, normals_, all_normals_;
  KdTree tree_;
};

struct FitScoreOptions {
  double sigma = 0.03;           // metres
  int max_body_vertices = 3000;  // an evenly strided subset of the body's vertices
  double max_normal_angle_degrees = 90;
  double plane_radius = 0.02;  // metres
  // Partial scans: the body's side counts only the vertices the scan could have seen, those
  // whose nearest scan point is within partial_reach (metres) and faces their way (normals
  // less than 90 degrees apart), and is their mean (0 when none is); canonicalStarts then
  // places the poses by the scan-to-body distance alone.
  bool partial = false;
  double partial_reach = 0.1;
};

// Checks sigma finite and > 0, max_body_vertices >= 1, max_normal_angle_degrees in
// [0, 180], plane_radius and partial_reach finite and >= 0; throws humanfit::Error naming
// the field. fitScore calls it.
void validateFitScoreOptions(const FitScoreOptions& options);

// Lower is better; 0 for a body on every scan point and every scan point on the body, at
// most 2. body: the fitted mesh (model faces), metres.
double fitScore(const ScoreSample& scan, const TriangleMesh& body, const FitScoreOptions& options = {});

struct CanonicalPose {
  std::string name;
  Eigen::VectorXd pose;  // 3#J axis-angle values, root included (zero)
};

// standing (the rest pose) for any model; arms_up, sitting, kneeling, squatting and
// crouching when the model has the default rig's joints (pelvis, spine_01..03, thigh_l,
// calf_l, foot_l, upperarm_l, lowerarm_l and the right side's; ball_l/_r when present),
// written in the conventions of bodymodel/src/pose_prior_defaults.cpp and inside
// defaultJointLimits.
std::vector<CanonicalPose> canonicalPoses(const BodyModel& model);

struct StartHypothesis {
  std::string name;       // "spectral", "standing", "sitting, reversed", ...
  BodyParameters start;   // as given
  BodyParameters coarse;  // after the coarse fit
  double score = 0.0;     // fitScore of the coarse fit
};

// The coarse fit's stages: rigid (10 iterations, refresh every 2, 1000 points), then pose
// (20, refresh 4, prior x10 annealed to x3, 1000 points). Why: docs/registration.md, "The starts".
std::vector<FitStageOptions> defaultCoarseStages();

struct HypothesisOptions {
  // The coarse fit of every start (FitOptions::stages; the other options as the chamfer
  // fit's): defaultCoarseStages().
  std::vector<FitStageOptions> coarse_stages = defaultCoarseStages();
  int coarse_model_vertices = 1500;  // FitOptions::model_to_scan_max_vertices of the coarse fit
  // Scan points the coarse fits see: all of a scan with at most this many, else an evenly
  // strided subset (the coarse stages use 1000; the rest only costs the fit's set-up and
  // its final distances, 0.5 s per start on a 214k-vertex mesh).
  int coarse_scan_points = 30000;
  int alignment_rotations = 8;  // headings tried per canonical pose
  // The scan's up direction when known (zero: unknown): no canonical pose is placed upside
  // down (InitialAlignmentOptions::up).
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  FitScoreOptions score;
  int score_points = 3000;
};

// Checks coarse_stages (not empty, each validateFitStageOptions), coarse_model_vertices >= 0,
// alignment_rotations, coarse_scan_points and score_points >= 1, up finite and the score options
// (validateFitScoreOptions); throws humanfit::Error naming the field. canonicalStarts and
// rankStarts call it.
void validateHypothesisOptions(const HypothesisOptions& options);

// The canonical poses placed on the scan, each facing the best way and the best way
// facing away ("<pose>" and "<pose>, reversed"), as starts (not yet coarse-fitted).
// scan: points in metres, and normals (used by a partial score: options.score.partial).
// Throws humanfit::Error when the scan is more than 3 times (or less than a third) as tall
// as the standing model.
std::vector<StartHypothesis> canonicalStarts(const BodyModel& model, const TriangleMesh& scan,
                                             const HypothesisOptions& options = {});

// canonicalStarts' starts of one pose: "<pose>" and, when one faces away, "<pose>, reversed".
std::vector<StartHypothesis> placedPose(const BodyModel& model, const TriangleMesh& scan,
                                        const CanonicalPose& canonical, const HypothesisOptions& options = {});

// Orders starts best (lowest score) first; starts of equal score keep their order.
void sortByScore(std::vector<StartHypothesis>& starts);

// Coarse-fits every start (fit_options with options.coarse_stages) and scores it; returns
// them best first (sortByScore). scan: the preprocessed scan (points, normals), metres. The starts are
// fitted on fit_options.num_threads threads, one start per thread at a time (each fit on
// one thread): the same results on any number of threads.
std::vector<StartHypothesis> rankStarts(const BodyModel& model, const TriangleMesh& scan,
                                        std::vector<StartHypothesis> starts, const FitOptions& fit_options,
                                        const HypothesisOptions& options = {});

}  // namespace humanfit
