#pragma once
// Fits the body model (shape, pose, translation and optionally scale) to a scan with Ceres.
//
// Energy (every data term is a mean over its pairs, so weights do not depend on the point
// count; distances are divided by FitOptions::distance_scale, and each loss's sigma is in
// metres):
//   E = w_s2m mean_i rho_s2m(d(scan_i, model)^2)      scan point -> closest model surface point
//     + w_m2s mean_j rho_m2s(d(model_j, scan)^2)      model vertex -> nearest scan point
//     + w_lm  mean_l rho_lm(|v_l - landmark_l|^2)     model vertex -> 3D landmark
//     + w_shape |b|^2                                 per-component Gaussian (betas ~ N(0, I))
//     + sum_k w_k |L_k (p - mu)|^2                    defaultPosePrior (root excluded), per
//                                                     joint: w_pose, or w_stiff for fingers
//     + w_limits |outside(p)|^2                       defaultJointLimits, soft
// Distances are point-to-plane (model face normal for scan-to-model, scan normal for
// model-to-scan when the scan has normals) or point-to-point. Pairs whose normals (when the
// scan has them; they must point out of the body) differ by more than
// normal_threshold_degrees are dropped.
//
// Stages (each a Ceres solve, restarted with fresh correspondences every
// refresh_every iterations): rigid (global rotation, translation, scale if fit_scale),
// pose (+ every joint), pose+shape (+ betas), fingers (pose+shape again, the fingers of the
// hands the scan resolves set free); each stage scales the prior weights
// (annealed from stiff to weak) and may use a subset of the scan points. Without initial
// parameters the fit starts from the model's rest pose after an initial alignment
// (initial_alignment.h) whose front/back ambiguity is settled by two short trial fits
// (alignment_trial_points).
//
// Pose blend shapes are not used (the analytic Jacobians leave them out): the fitted mesh
// is the model evaluated without them.

#include <Eigen/Core>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "humanfit/bodymodel/body_model.h"
#include "humanfit/bodymodel/forward.h"
#include "humanfit/bodymodel/pose_prior.h"
#include "humanfit/core/mesh.h"
#include "humanfit/core/progress.h"
#include "humanfit/fitting/robust_loss.h"

namespace humanfit {

// One robust data term.
struct DataTermOptions {
  double weight = 1.0;
  LossType loss = LossType::Cauchy;
  double loss_sigma = 0.01;    // noise scale of the loss, metres
  bool point_to_plane = true;  // false: point-to-point
};

// Checks weight finite and >= 0 and loss_sigma finite and > 0; throws humanfit::Error
// naming the field. validateFitOptions calls it for each of the fit's data terms.
void validateDataTermOptions(const DataTermOptions& options);

struct FitStageOptions {
  std::string name;
  bool fit_pose = false;   // every joint's rotation (the global rotation is always free)
  bool fit_shape = false;  // the betas
  int iterations = 10;     // Ceres iterations in total for the stage
  int refresh_every = 5;   // iterations between correspondence updates
  // Multiply the pose and shape prior weights in this stage, annealed geometrically from
  // prior_scale (first correspondence round) to final_prior_scale over the first half of
  // the stage's rounds, then held: a stiff prior early keeps the pose out of local minima
  // while the correspondences are poor, a weak one late lets the data decide (SMPLify,
  // Bogo et al. 2016, anneals its prior weights the same way). The stage stops early on
  // convergence only once the annealing is done.
  double prior_scale = 1.0;
  double final_prior_scale = 1.0;
  // Scan points used in this stage: all when 0 or when the scan has at most this many,
  // else an evenly strided subset (the early stages only need the coarse shape; the
  // per-iteration cost is linear in the points used).
  int max_points = 0;
  // A fingers stage: the stiff joints (the fingers) of the hands the scan resolves
  // (FitOptions::finger_min_scan_points) take pose_prior_weight instead of
  // stiff_joint_prior_weight, and every scan point within 3 cm of those hands and every
  // vertex of them join the stage's data. Skipped when the scan resolves no hand. Meant to
  // come last: with the body already fitted, the fingers start from good correspondences
  // (docs/fitting.md, "Fingers").
  bool fit_fingers = false;
};

// Checks iterations and refresh_every >= 1, max_points >= 0, prior_scale and
// final_prior_scale finite and > 0; throws humanfit::Error naming the field.
// validateFitOptions calls it for each stage.
void validateFitStageOptions(const FitStageOptions& options);

// The default stages: rigid (12 iterations, refresh every 3, 2000 points), pose (20,
// refresh 5, prior x30, 5000 points), pose+shape (90, refresh 5, prior x10 annealed to x1,
// 10000 points), fingers (40, refresh 5, 10000 points plus those near the resolved hands).
// Why these: docs/fitting.md, "The default stages".
std::vector<FitStageOptions> defaultFitStages();

struct FitOptions {
  // The stages, in order.
  std::vector<FitStageOptions> stages = defaultFitStages();
  // Number of betas fitted (at most the model's); the rest stay zero.
  int num_shape = 10;
  // Also fit the global scale (scans in unknown units); off: scale stays as initialised.
  bool fit_scale = false;

  // Distances are divided by this (metres) before the losses: the unit of the data terms.
  double distance_scale = 0.01;
  DataTermOptions scan_to_model = {1.0, LossType::Cauchy, 0.01, true};
  // Weaker than scan-to-model: model vertices in hidden or concave places (mouth, between
  // fingers and toes) pair with wrong scan points (docs/fitting.md, "Weights").
  DataTermOptions model_to_scan = {0.1, LossType::Cauchy, 0.01, true};
  // Model vertices used for the model-to-scan term: every vertex if the model has at
  // most this many, else an evenly strided subset.
  int model_to_scan_max_vertices = 4000;
  // Pairs with normals further apart than this (degrees) are dropped; 180 keeps all.
  double normal_threshold_degrees = 60.0;
  // Landmarks are points: point_to_plane must stay false.
  DataTermOptions landmarks = {10.0, LossType::LeastSquares, 0.01, false};

  double shape_prior_weight = 1e-4;
  // The priors' weights (see the energy above; each stage scales them by its prior_scale).
  // The data terms are means, so these are relative to one whole data term
  // (docs/fitting.md, "Weights").
  double pose_prior_weight = 1e-3;
  // The Gaussian pose prior; null: defaultPosePrior(model) (hand-set). Another one, e.g.
  // estimatePosePrior() of retargeted motion capture, must be for the model's joints.
  std::shared_ptr<const GaussianPosePrior> pose_prior;
  // Joints whose name starts with one of these prefixes (the fingers of the default rig)
  // have their pose prior weighted by stiff_joint_prior_weight instead: scans resolve
  // them poorly, so they are held near the prior mean (rest) rather than left free.
  std::vector<std::string> stiff_joint_prefixes = {"thumb_", "index_", "middle_", "ring_", "pinky_"};
  double stiff_joint_prior_weight = 3e-2;
  // A fingers stage fits a hand only when at least this many scan points lie within 1 cm
  // of its vertices; the others keep their stiff prior.
  int finger_min_scan_points = 300;
  // Of the scan points within 3 cm of a fitted hand, a fingers stage uses at most this many
  // per hand (evenly strided; 0: all): the stage's cost grows with them, and a dense scan
  // has many (a 50,000-point cloud about 1,000 within 1 cm of each hand, a remeshed scan
  // of 214,000 vertices, dense at the fingers, 23,000 to 29,000).
  int finger_max_scan_points = 5000;
  double joint_limits_weight = 1.0;

  // Partial scans (single views, cropped scans): the scan pulls the model everywhere, but
  // model vertices are pulled to the scan only where it could have seen them: where their
  // nearest scan point is within partial_support_distance (metres) and its normal agrees
  // with theirs. 0 (the default): no model-to-scan term at all, since the silhouette's
  // vertices pair with the view's edge (docs/fitting.md, "Partial scans").
  bool partial = false;
  double partial_support_distance = 0.0;
  // Scans with many outliers (FitOptions::outliers):
  // 1. Before anything else (alignment included), isolated points are set aside: those
  //    whose outliers_isolation_k-th nearest scan neighbour is farther than
  //    outliers_isolation_factor times the median of that distance over the scan
  //    (scattered outliers sit in space, an order of magnitude sparser than the surface;
  //    PCL's statistical outlier removal works the same way). 0 for either keeps every
  //    point. They still get residual distances; FitResult::isolated_points counts them.
  // 2. The initial alignment runs a trimmed ICP (InitialAlignmentOptions::outliers) and
  //    scores candidates by the closest half of the pairs.
  // 3. Each round drops, in each direction, the pairs longer than max(outliers_min_cutoff,
  //    outliers_cutoff_factor * 1.4826 * median pair length) (1.4826 x the median absolute
  //    deviation estimates a Gaussian sigma); the model-to-scan weight is multiplied by
  //    outliers_model_to_scan_factor.
  // Why all three steps: docs/fitting.md, "Outliers".
  bool outliers = false;
  int outliers_isolation_k = 8;
  double outliers_isolation_factor = 3.0;
  double outliers_model_to_scan_factor = 1.0;
  double outliers_cutoff_factor = 3.0;
  double outliers_min_cutoff = 0.1;  // metres

  // Initial alignment (when FitInput has no initial parameters): candidate rotations
  // about the up axis, rigid ICP iterations per candidate, scan points used.
  int alignment_rotations = 8;
  int alignment_iterations = 4;
  int alignment_points = 1000;
  // Then both the best candidate and the best one facing the other way are refined by a
  // short trial fit (rigid 6 iterations, pose 10, on alignment_trial_points scan points)
  // and the one whose trial ends closer to the scan (90% trimmed mean squared distance,
  // both directions unless partial) is fitted. 0: no trials, the best candidate is fitted.
  int alignment_trial_points = 1000;

  // Threads of the body's Jacobians; the Ceres solve itself runs on one, so a fit gives the
  // same result for any thread count.
  int num_threads = 2;
};

struct FitInput {
  Points points;                             // #P by 3 scan points (required, finite)
  Points normals;                            // empty or #P by 3 unit normals pointing out of the body
  Eigen::VectorXd confidences;               // empty or #P weights >= 0 of the scan-to-model pairs
  Triangles faces;                           // empty or the scan's triangles (not used by the fit yet)
  std::map<int, Eigen::Vector3d> landmarks;  // model vertex -> 3D scan position
  std::optional<BodyParameters> initial;     // start here instead of aligning the rest pose
};

struct FitStageReport {
  std::string name;
  double initial_cost = 0.0;  // Ceres cost (1/2 sum of the loss) at the stage's start
  double final_cost = 0.0;    // and end, each with the correspondences of its solve
  int iterations = 0;         // Ceres iterations run
  int refreshes = 0;          // correspondence updates
  double seconds = 0.0;
  std::string detail;  // a fingers stage: which hands it fitted, and why
};

struct FitResult {
  BodyParameters parameters;
  TriangleMesh mesh;                   // the fitted body (model faces)
  Eigen::VectorXd residual_distances;  // #P: distance of each scan point to the fitted mesh, metres
  std::vector<FitStageReport> stages;
  double alignment_seconds = 0.0;
  int isolated_points = 0;  // outliers mode: scan points set aside as isolated

  // One line per stage plus the residual statistics.
  std::string summary() const;
};

// Throws humanfit::Error naming the first option out of its range, or one that does not
// fit the model (num_shape, the pose prior's size). Fitter's constructor calls it.
void validateFitOptions(const FitOptions& options, const BodyModel& model);

class Fitter {
 public:
  // The model must outlive the fitter. Throws humanfit::Error on bad options (unknown loss
  // name, non-positive scales, num_shape above the model's, a stage with iterations < 1).
  Fitter(const BodyModel& model, FitOptions options = {});

  // Throws humanfit::Error on bad input: no points, a non-finite point, normals or
  // confidences of the wrong size, a landmark naming a vertex outside the model, initial
  // parameters of the wrong size, a scan more than 3 times (or less than a third) as tall
  // as the model while fit_scale is off.
  FitResult fit(const FitInput& input, const ProgressCallback& progress = {}) const;

  const FitOptions& options() const { return options_; }

 private:
  const BodyModel& model_;
  FitOptions options_;
};

}  // namespace humanfit
