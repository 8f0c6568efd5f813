// The staged Ceres fit: alignment, then per stage rounds of (correspondences, solve).
#include "humanfit/fitting/fitter.h"

#include "hand_regions.h"
#include "trimmed_mean.h"

#include <ceres/problem.h>
#include <ceres/solver.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include "humanfit/bodymodel/pose_prior.h"
#include "humanfit/core/closest_point.h"
#include "humanfit/core/error.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/fitting/internal/body_evaluation_callback.h"
#include "humanfit/fitting/internal/correspondence_costs.h"
#include "humanfit/fitting/fit_correspondences.h"
#include "humanfit/fitting/initial_alignment.h"
#include "humanfit/fitting/isolated_points.h"
#include "humanfit/fitting/internal/prior_costs.h"
#include "humanfit/fitting/robust_loss.h"

namespace humanfit {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// validateDataTermOptions, its message prefixed with the term's place in FitOptions.
void validateTerm(const DataTermOptions& term, const std::string& name) {
  try {
    validateDataTermOptions(term);
  } catch (const Error& error) {
    throw Error("fit options: " + name + ": " + error.what());
  }
}

void validateInput(const BodyModel& model, const FitInput& input) {
  const Eigen::Index count = input.points.rows();
  if (count == 0) throw Error("fit: the scan has no points");
  for (Eigen::Index i = 0; i < count; ++i) {
    if (!input.points.row(i).allFinite()) {
      throw Error("fit: scan point " + std::to_string(i) + " is not finite (NaN or infinity)");
    }
  }
  if (input.normals.rows() != 0 && input.normals.rows() != count) {
    throw Error("fit: the scan has " + std::to_string(count) + " points but " + std::to_string(input.normals.rows()) +
                " normals (expected one per point or none)");
  }
  for (Eigen::Index i = 0; i < input.normals.rows(); ++i) {
    if (!input.normals.row(i).allFinite()) throw Error("fit: scan normal " + std::to_string(i) + " is not finite");
  }
  if (input.confidences.size() != 0 && input.confidences.size() != count) {
    throw Error("fit: the scan has " + std::to_string(count) + " points but " +
                std::to_string(input.confidences.size()) + " confidences (expected one per point or none)");
  }
  for (Eigen::Index i = 0; i < input.confidences.size(); ++i) {
    if (!(input.confidences[i] >= 0.0) || !std::isfinite(input.confidences[i])) {
      throw Error("fit: confidence " + std::to_string(i) + " is " + std::to_string(input.confidences[i]) +
                  " (expected a finite value >= 0)");
    }
  }
  for (const auto& [vertex, position] : input.landmarks) {
    if (vertex < 0 || vertex >= model.numVertices()) {
      throw Error("fit: landmark vertex " + std::to_string(vertex) + " does not exist (the model has " +
                  std::to_string(model.numVertices()) + " vertices)");
    }
    if (!position.allFinite()) throw Error("fit: landmark of vertex " + std::to_string(vertex) + " is not finite");
  }
  if (input.initial) {
    if (input.initial->pose.size() != 3 * model.numJoints()) {
      throw Error("fit: the initial pose has " + std::to_string(input.initial->pose.size()) + " values; the model's " +
                  std::to_string(model.numJoints()) + " joints need " + std::to_string(3 * model.numJoints()));
    }
    if (input.initial->shape.size() > model.numShapeComponents()) {
      throw Error("fit: the initial shape has " + std::to_string(input.initial->shape.size()) +
                  " betas; the model has " + std::to_string(model.numShapeComponents()));
    }
    if (!(input.initial->scale > 0.0)) throw Error("fit: the initial scale must be positive");
  }
}

// `kept` (<= count) evenly strided indices of `count`, ascending: n count / kept.
template <typename Index>
std::vector<Index> stridedIndices(Index count, Index kept) {
  std::vector<Index> indices(static_cast<std::size_t>(kept));
  for (Index n = 0; n < kept; ++n) indices[n] = static_cast<Index>(static_cast<long long>(n) * count / kept);
  return indices;
}

std::vector<int> stridedVertices(int num_vertices, int max_count) {
  return stridedIndices(num_vertices, std::min(num_vertices, max_count));
}

// The scan points (with their normals and confidences) one stage uses: all, or an evenly
// strided subset of max_points of them.
struct StagePoints {
  Points points;
  Points normals;
  Eigen::VectorXd confidences;
};

// The given rows of the input's points, normals and confidences.
StagePoints selectRows(const FitInput& input, const std::vector<Eigen::Index>& rows) {
  const auto count = static_cast<Eigen::Index>(rows.size());
  StagePoints subset;
  subset.points.resize(count, 3);
  if (input.normals.rows() > 0) subset.normals.resize(count, 3);
  if (input.confidences.size() > 0) subset.confidences.resize(count);
  for (Eigen::Index n = 0; n < count; ++n) {
    subset.points.row(n) = input.points.row(rows[n]);
    if (input.normals.rows() > 0) subset.normals.row(n) = input.normals.row(rows[n]);
    if (input.confidences.size() > 0) subset.confidences[n] = input.confidences[rows[n]];
  }
  return subset;
}

// Ascending rows of an evenly strided subset of max_points of `count` rows (all when
// max_points is 0 or at least count).
std::vector<Eigen::Index> stridedRows(Eigen::Index count, int max_points) {
  return stridedIndices(count, max_points <= 0 ? count : std::min<Eigen::Index>(count, max_points));
}

StagePoints stagePoints(const FitInput& input, int max_points) {
  const Eigen::Index count = input.points.rows();
  if (max_points <= 0 || count <= max_points) return {input.points, input.normals, input.confidences};
  return selectRows(input, stridedRows(count, max_points));
}

// The union of two ascending lists.
template <typename Index>
std::vector<Index> sortedUnion(const std::vector<Index>& a, const std::vector<Index>& b) {
  std::vector<Index> both;
  std::set_union(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(both));
  return both;
}

// Outliers mode: `input` without its isolated points (FitOptions::outliers_isolation_k);
// `removed` counts them.
FitInput withoutIsolatedPoints(const FitInput& input, int k, double factor, int& removed) {
  removed = 0;
  if (k <= 0 || factor <= 0.0) return input;
  const std::vector<char> isolated = isolatedPoints(input.points, k, factor);
  std::vector<Eigen::Index> kept;
  for (Eigen::Index i = 0; i < input.points.rows(); ++i) {
    if (!isolated[i]) kept.push_back(i);
  }
  removed = static_cast<int>(input.points.rows() - static_cast<Eigen::Index>(kept.size()));
  if (removed == 0) return input;
  StagePoints rows = selectRows(input, kept);
  FitInput filtered = input;
  filtered.points = std::move(rows.points);
  filtered.normals = std::move(rows.normals);
  filtered.confidences = std::move(rows.confidences);
  return filtered;
}

// Everything one round adds to a ceres::Problem.
class RoundProblem {
 public:
  RoundProblem(BodyEvaluationCallback& body, BodyParameterBlocks& blocks) : body_(body), blocks_(blocks) {
    ceres::Problem::Options options;
    options.evaluation_callback = &body;
    problem_ = std::make_unique<ceres::Problem>(options);
  }

  // Pairs of one data term; confidences[scan index] multiplies a pair's term weight (empty:
  // all 1). Pairs moved by the same joints share one residual block.
  void addPairs(const std::vector<Correspondence>& pairs, const Points& targets, const DataTermOptions& term,
                double weight, double distance_scale, bool point_to_plane, const Eigen::VectorXd& confidences) {
    if (pairs.empty() || weight <= 0.0) return;
    const RobustLoss loss = makeRobustLoss(term.loss, term.loss_sigma / distance_scale);
    const double pair_weight = weight / static_cast<double>(pairs.size());
    std::map<std::vector<int>, std::unique_ptr<CorrespondenceGroupCost>> groups;
    for (const Correspondence& pair : pairs) {
      double w = pair_weight;
      if (confidences.size() > 0) w *= confidences[pair.scan_index];
      if (w <= 0.0) continue;
      std::vector<int> joints = jointsMoving(body_, pair.model_point);
      std::unique_ptr<CorrespondenceGroupCost>& group = groups[joints];
      if (!group) {
        group =
            std::make_unique<CorrespondenceGroupCost>(body_, std::move(joints), loss, point_to_plane, distance_scale);
      }
      group->addPair(pair.model_point, targets.row(pair.scan_index).transpose(), pair.normal, w);
      for (int c = 0; c < pair.model_point.num_corners; ++c) used_vertices_.push_back(pair.model_point.vertices[c]);
    }
    for (auto& [joints, group] : groups) {
      const std::vector<double*> blocks = group->parameterBlocks(blocks_);
      problem_->AddResidualBlock(group.release(), nullptr, blocks);
    }
  }

  ceres::Problem& problem() { return *problem_; }
  std::vector<int>& usedVertices() { return used_vertices_; }

 private:
  BodyEvaluationCallback& body_;
  BodyParameterBlocks& blocks_;
  std::unique_ptr<ceres::Problem> problem_;
  std::vector<int> used_vertices_;
};

// Outliers mode: removes the pairs longer than the cutoff of FitOptions::outliers.
void dropLongPairs(const FitOptions& options, std::vector<Correspondence>& pairs) {
  if (pairs.empty()) return;
  std::vector<double> lengths;
  for (const Correspondence& pair : pairs) lengths.push_back(std::sqrt(pair.squared_distance));
  const double cutoff = robustLengthCutoff(lengths, options.outliers_cutoff_factor, options.outliers_min_cutoff);
  pairs.erase(std::remove_if(pairs.begin(), pairs.end(),
                             [&](const Correspondence& pair) { return pair.squared_distance > cutoff * cutoff; }),
              pairs.end());
}

// Partial scans: model vertices with no scan point within support_distance lie where the
// scan could not see them, and are not pulled to it.
void dropUnsupportedPairs(double support_distance, std::vector<Correspondence>& pairs) {
  pairs.erase(std::remove_if(pairs.begin(), pairs.end(),
                             [&](const Correspondence& pair) {
                               return pair.squared_distance > support_distance * support_distance;
                             }),
              pairs.end());
}

// What every run of the stages shares: the scan's k-d tree, the priors, the landmarks.
struct FitSetup {
  const BodyModel& model;
  const FitOptions& options;
  const FitInput& input;
  KdTree scan_tree;
  std::vector<int> model_to_scan_vertices;
  GaussianPosePrior pose_prior;
  Eigen::VectorXd joint_prior_weights;  // #J: pose prior weight per joint
  JointLimits joint_limits;
  double cos_threshold;
  double model_to_scan_weight;
  Points landmark_targets;
  std::vector<Correspondence> landmark_pairs;
  HandRegions hand_regions;

  FitSetup(const BodyModel& model_in, const FitOptions& options_in, const FitInput& input_in)
      : model(model_in),
        options(options_in),
        input(input_in),
        scan_tree(input_in.points),
        model_to_scan_vertices(stridedVertices(model_in.numVertices(), options_in.model_to_scan_max_vertices)),
        pose_prior(options_in.pose_prior ? *options_in.pose_prior : defaultPosePrior(model_in)),
        joint_prior_weights(Eigen::VectorXd::Constant(model_in.numJoints(), options_in.pose_prior_weight)),
        joint_limits(defaultJointLimits(model_in)),
        cos_threshold(std::cos(options_in.normal_threshold_degrees * M_PI / 180.0)),
        model_to_scan_weight(
            options_in.partial && options_in.partial_support_distance <= 0.0 ? 0.0 : options_in.model_to_scan.weight),
        landmark_targets(input_in.landmarks.size(), 3),
        hand_regions(model_in, options_in.stiff_joint_prefixes) {
    for (int k = 1; k < model.numJoints(); ++k) {
      for (const std::string& prefix : options.stiff_joint_prefixes) {
        if (model.joint_names[k].rfind(prefix, 0) == 0) joint_prior_weights[k] = options.stiff_joint_prior_weight;
      }
    }
    if (options.outliers) model_to_scan_weight *= options.outliers_model_to_scan_factor;
    for (const auto& [vertex, position] : input.landmarks) {
      Correspondence pair;
      pair.model_point.vertices[0] = vertex;
      pair.scan_index = static_cast<int>(landmark_pairs.size());
      landmark_targets.row(pair.scan_index) = position.transpose();
      landmark_pairs.push_back(pair);
    }
  }
};

// Runs `stages` from `start`; appends one report per stage to *reports (if given) and
// returns the fitted parameters.
// A stage's data: the scan points it uses, the model vertices of its model-to-scan term
// and the per-joint pose prior weights (a fingers stage frees the resolved hands' fingers).
struct StageData {
  StagePoints scan;
  std::vector<int> model_vertices;
  Eigen::VectorXd prior_weights;
};

// The data of `stage` at the current body, or nothing for a fingers stage when the scan
// resolves no hand (report.detail says which hands were resolved, and why).
std::optional<StageData> stageData(const FitSetup& setup, const FitStageOptions& stage, BodyEvaluationCallback& body,
                                   FitStageReport& report) {
  StageData data;
  data.model_vertices = setup.model_to_scan_vertices;
  data.prior_weights = setup.joint_prior_weights;
  if (!stage.fit_fingers) {
    data.scan = stagePoints(setup.input, stage.max_points);
    return data;
  }
  body.evaluate(false);
  const ResolvedHands hands = resolvedHands(setup.model, setup.hand_regions, body.vertices(), setup.scan_tree,
                                            setup.options.finger_min_scan_points, setup.options.finger_max_scan_points);
  report.detail = hands.detail;
  if (hands.vertices.empty()) return std::nullopt;
  data.scan =
      selectRows(setup.input, sortedUnion(stridedRows(setup.input.points.rows(), stage.max_points), hands.scan_rows));
  data.model_vertices = sortedUnion(setup.model_to_scan_vertices, hands.vertices);
  for (int k = 1; k < setup.model.numJoints(); ++k) {
    if (hands.free_joint[k]) data.prior_weights[k] = std::min(data.prior_weights[k], setup.options.pose_prior_weight);
  }
  return data;
}

// The round's data terms: scan -> model, model -> scan and landmark pairs at the current body.
void addDataTerms(const FitSetup& setup, const StageData& data, BodyEvaluationCallback& body,
                  MeshClosestPoint& model_surface, RoundProblem& round) {
  const FitOptions& options = setup.options;
  const FitInput& input = setup.input;
  body.evaluate(false);
  model_surface.update(body.vertices());
  std::vector<Correspondence> scan_pairs = scanToModelCorrespondences(
      model_surface, body.vertices(), setup.model.faces, data.scan.points, data.scan.normals, setup.cos_threshold);
  if (options.outliers) dropLongPairs(options, scan_pairs);
  std::vector<Correspondence> model_pairs =
      setup.model_to_scan_weight > 0.0
          ? modelToScanCorrespondences(body.vertices(), setup.model.faces, data.model_vertices, setup.scan_tree,
                                       input.normals, setup.cos_threshold)
          : std::vector<Correspondence>();
  if (options.outliers) dropLongPairs(options, model_pairs);
  if (options.partial) dropUnsupportedPairs(options.partial_support_distance, model_pairs);
  round.addPairs(scan_pairs, data.scan.points, options.scan_to_model, options.scan_to_model.weight,
                 options.distance_scale, options.scan_to_model.point_to_plane, data.scan.confidences);
  round.addPairs(model_pairs, input.points, options.model_to_scan, setup.model_to_scan_weight, options.distance_scale,
                 options.model_to_scan.point_to_plane && input.normals.rows() > 0, Eigen::VectorXd());
  round.addPairs(setup.landmark_pairs, setup.landmark_targets, options.landmarks, options.landmarks.weight,
                 options.distance_scale, false, Eigen::VectorXd());
}

// The stage's priors, their weights times prior_scale: shape prior, pose prior, joint limits.
void addPriorTerms(const FitSetup& setup, const FitStageOptions& stage, const StageData& data, double prior_scale,
                   BodyParameterBlocks& blocks, ceres::Problem& problem) {
  const FitOptions& options = setup.options;
  const int num_joints = setup.model.numJoints();
  if (stage.fit_shape && options.num_shape > 0 && options.shape_prior_weight > 0.0) {
    problem.AddResidualBlock(makeShapePriorCost(options.num_shape, prior_scale * options.shape_prior_weight), nullptr,
                             blocks.shape.data());
  }
  if (stage.fit_pose && data.prior_weights.tail(num_joints - 1).maxCoeff() > 0.0) {
    std::vector<double*> joint_blocks;
    for (int k = 0; k < num_joints; ++k) joint_blocks.push_back(blocks.jointBlock(k));
    problem.AddResidualBlock(makePosePriorCost(setup.pose_prior, prior_scale * data.prior_weights), nullptr,
                             joint_blocks);
  }
  if (stage.fit_pose && options.joint_limits_weight > 0.0) {
    for (int k = 1; k < num_joints; ++k) {
      problem.AddResidualBlock(makeJointLimitCost(setup.joint_limits, k, options.joint_limits_weight), nullptr,
                               blocks.jointBlock(k));
    }
  }
}

// Free blocks: the global rotation and translation always, the rest per stage.
void holdStageConstants(const FitSetup& setup, const FitStageOptions& stage, BodyParameterBlocks& blocks,
                        ceres::Problem& problem) {
  for (int k = 1; k < setup.model.numJoints(); ++k) {
    if (!stage.fit_pose && problem.HasParameterBlock(blocks.jointBlock(k))) {
      problem.SetParameterBlockConstant(blocks.jointBlock(k));
    }
  }
  if (setup.options.num_shape > 0 && !stage.fit_shape && problem.HasParameterBlock(blocks.shape.data())) {
    problem.SetParameterBlockConstant(blocks.shape.data());
  }
  if (!setup.options.fit_scale && problem.HasParameterBlock(&blocks.scale)) {
    problem.SetParameterBlockConstant(&blocks.scale);
  }
}

int numRounds(const FitStageOptions& stage) {
  return (stage.iterations + stage.refresh_every - 1) / stage.refresh_every;
}

// The stages in order from `start`, each a series of Ceres solves of refresh_every
// iterations with fresh correspondences; reports (when given) get one entry per stage.
BodyParameters runStages(const FitSetup& setup, const std::vector<FitStageOptions>& stages, const BodyParameters& start,
                         const ProgressCallback& progress, const std::string& progress_prefix,
                         std::vector<FitStageReport>* reports) {
  const BodyModel& model = setup.model;
  const FitOptions& options = setup.options;
  BodyParameterBlocks blocks = BodyParameterBlocks::fromParameters(model, start, options.num_shape);
  BodyEvaluationCallback body(model, blocks, options.num_threads);
  body.evaluate(false);
  TriangleMesh posed;
  posed.vertices = body.vertices();
  posed.faces = model.faces;
  MeshClosestPoint model_surface(posed);

  int total_rounds = 0;
  for (const FitStageOptions& stage : stages) total_rounds += numRounds(stage);
  int rounds_done = 0;
  for (const FitStageOptions& stage : stages) {
    const Clock::time_point stage_start = Clock::now();
    FitStageReport report;
    report.name = stage.name;
    const int num_rounds = numRounds(stage);
    const std::optional<StageData> data = stageData(setup, stage, body, report);
    if (!data) {
      rounds_done += num_rounds;
      report.seconds = secondsSince(stage_start);
      if (reports) reports->push_back(report);
      continue;
    }
    const int annealing_rounds = stage.prior_scale == stage.final_prior_scale ? 0 : std::max(1, num_rounds / 2);
    int iterations_left = stage.iterations;
    for (int round_index = 0; iterations_left > 0; ++round_index) {
      const double prior_scale =
          stage.prior_scale *
          std::pow(stage.final_prior_scale / stage.prior_scale,
                   annealing_rounds == 0 ? 0.0 : std::min(1.0, double(round_index) / annealing_rounds));
      RoundProblem round(body, blocks);
      addDataTerms(setup, *data, body, model_surface, round);
      ceres::Problem& problem = round.problem();
      addPriorTerms(setup, stage, *data, prior_scale, blocks, problem);
      if (problem.NumResidualBlocks() == 0) throw Error("fit: no correspondences (every pair was rejected)");
      std::vector<int>& used = round.usedVertices();
      std::sort(used.begin(), used.end());
      used.erase(std::unique(used.begin(), used.end()), used.end());
      body.setJacobianVertices(used);
      holdStageConstants(setup, stage, blocks, problem);

      ceres::Solver::Options solver_options;
      solver_options.max_num_iterations = std::min(stage.refresh_every, iterations_left);
      // One thread: Ceres sums per-thread partial costs and gradients, whose rounding would
      // make a fit depend on the thread count. The body's Jacobians use num_threads.
      solver_options.num_threads = 1;
      solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
      ceres::Solver::Summary summary;
      ceres::Solve(solver_options, &problem, &summary);
      const int iterations = std::max(0, static_cast<int>(summary.iterations.size()) - 1);
      if (report.refreshes == 0) report.initial_cost = summary.initial_cost;
      report.final_cost = summary.final_cost;
      report.iterations += iterations;
      report.refreshes += 1;
      iterations_left -= std::max(1, solver_options.max_num_iterations);
      ++rounds_done;
      if (progress) progress(progress_prefix + stage.name, static_cast<double>(rounds_done) / total_rounds);
      // Converged before the budget with these correspondences and hardly better than
      // the last ones: the next rounds would only repeat them; stop the stage.
      if (round_index >= annealing_rounds && iterations < solver_options.max_num_iterations &&
          summary.initial_cost - summary.final_cost <= 1e-6 * std::max(summary.initial_cost, 1e-12)) {
        break;
      }
    }
    report.seconds = secondsSince(stage_start);
    if (reports) reports->push_back(report);
  }
  return blocks.toParameters();
}

// The short fits that settle the initial alignment's front/back ambiguity
// (FitOptions::alignment_trial_points).
std::vector<FitStageOptions> alignmentTrialStages(int points) {
  FitStageOptions rigid;
  rigid.name = "rigid";
  rigid.iterations = 6;
  rigid.refresh_every = 3;
  rigid.max_points = points;
  FitStageOptions pose;
  pose.name = "pose";
  pose.fit_pose = true;
  pose.iterations = 10;
  pose.refresh_every = 5;
  pose.prior_scale = 30.0;
  pose.final_prior_scale = 30.0;
  pose.max_points = points;
  return {rigid, pose};
}

// How far the body of `parameters` lies from the scan: 90% trimmed mean squared distance
// scan point -> model surface over max_points scan points, plus (unless partial) model
// vertex -> nearest scan point over the model-to-scan vertices. Metres squared.
double distanceScore(const FitSetup& setup, const BodyParameters& parameters, int max_points) {
  ForwardOptions no_blend_shapes;
  no_blend_shapes.use_pose_blend_shapes = false;
  TriangleMesh mesh;
  mesh.vertices = evaluateBody(setup.model, parameters, no_blend_shapes).vertices;
  mesh.faces = setup.model.faces;
  const MeshClosestPoint surface(mesh);
  std::vector<SurfacePoint> closest;
  surface.closestAll(stagePoints(setup.input, max_points).points, closest);
  std::vector<double> squared;
  for (const SurfacePoint& point : closest) squared.push_back(point.squared_distance);
  const double kept_fraction = scoreKeptFraction(setup.options.outliers);
  double score = trimmedMean(squared, kept_fraction);
  if (!setup.options.partial) {
    Points queries(setup.model_to_scan_vertices.size(), 3);
    for (size_t n = 0; n < setup.model_to_scan_vertices.size(); ++n) {
      queries.row(n) = mesh.vertices.row(setup.model_to_scan_vertices[n]);
    }
    Eigen::VectorXd nearest_squared;
    setup.scan_tree.nearestIndices(queries, &nearest_squared);
    score += trimmedMean(std::vector<double>(nearest_squared.data(), nearest_squared.data() + nearest_squared.size()),
                         kept_fraction);
  }
  return score;
}

}  // namespace

std::string FitResult::summary() const {
  std::ostringstream out;
  out.precision(4);
  if (isolated_points > 0) out << "isolated points set aside: " << isolated_points << "\n";
  out << "initial alignment: " << alignment_seconds << " s\n";
  for (const FitStageReport& stage : stages) {
    out << "stage " << stage.name << ": cost " << stage.initial_cost << " -> " << stage.final_cost << ", "
        << stage.iterations << " iterations, " << stage.refreshes << " correspondence updates, " << stage.seconds
        << " s" << (stage.detail.empty() ? "" : " (" + stage.detail + ")") << "\n";
  }
  if (residual_distances.size() > 0) {
    std::vector<double> sorted(residual_distances.data(), residual_distances.data() + residual_distances.size());
    std::sort(sorted.begin(), sorted.end());
    out << "scan-to-fit distance: mean " << 1000.0 * residual_distances.mean() << " mm, median "
        << 1000.0 * sorted[sorted.size() / 2] << " mm, 90% " << 1000.0 * sorted[sorted.size() * 9 / 10] << " mm\n";
  }
  return out.str();
}

void validateFitOptions(const FitOptions& options, const BodyModel& model) {
  if (options.num_shape < 0 || options.num_shape > model.numShapeComponents()) {
    throw Error("fit options: num_shape is " + std::to_string(options.num_shape) + " but the model has " +
                std::to_string(model.numShapeComponents()) + " shape components");
  }
  if (!(options.distance_scale > 0.0)) throw Error("fit options: distance_scale must be positive");
  if (options.pose_prior && options.pose_prior->numPoseValues() != 3 * model.numJoints()) {
    throw Error("fit options: the pose prior has " + std::to_string(options.pose_prior->numPoseValues()) +
                " values but the model's pose has " + std::to_string(3 * model.numJoints()));
  }
  if (options.outliers_isolation_k < 0 || !(options.outliers_isolation_factor >= 0.0)) {
    throw Error("fit options: outliers_isolation_k and outliers_isolation_factor must be >= 0 (0: keep every point)");
  }
  if (!(options.outliers_cutoff_factor > 0.0) || !(options.outliers_min_cutoff >= 0.0)) {
    throw Error("fit options: outliers_cutoff_factor must be positive and outliers_min_cutoff >= 0");
  }
  if (options.stages.empty()) throw Error("fit options: no stages");
  if (options.finger_max_scan_points < 0) {
    throw Error("fit options: finger_max_scan_points must be >= 0, got " +
                std::to_string(options.finger_max_scan_points));
  }
  if (options.finger_min_scan_points < 0) {
    throw Error("fit options: finger_min_scan_points must be >= 0, got " +
                std::to_string(options.finger_min_scan_points));
  }
  for (const FitStageOptions& stage : options.stages) validateFitStageOptions(stage);
  validateTerm(options.scan_to_model, "scan_to_model");
  validateTerm(options.model_to_scan, "model_to_scan");
  validateTerm(options.landmarks, "landmarks");
  if (options.landmarks.point_to_plane) {
    throw Error(
        "fit options: landmarks.point_to_plane must be false: a landmark is a point, with no plane to slide on");
  }
  for (double w : {options.shape_prior_weight, options.pose_prior_weight, options.stiff_joint_prior_weight,
                   options.joint_limits_weight}) {
    if (!(w >= 0.0) || !std::isfinite(w)) throw Error("fit options: prior weights must be finite values >= 0");
  }
  if (!(options.normal_threshold_degrees >= 0.0 && options.normal_threshold_degrees <= 180.0)) {
    throw Error("fit options: normal_threshold_degrees must be in [0, 180], got " +
                std::to_string(options.normal_threshold_degrees));
  }
  if (!(options.outliers_model_to_scan_factor >= 0.0) || !std::isfinite(options.outliers_model_to_scan_factor)) {
    throw Error("fit options: outliers_model_to_scan_factor must be finite and >= 0, got " +
                std::to_string(options.outliers_model_to_scan_factor));
  }
  if (!(options.partial_support_distance >= 0.0) || !std::isfinite(options.partial_support_distance)) {
    throw Error("fit options: partial_support_distance must be a finite distance >= 0 (metres), got " +
                std::to_string(options.partial_support_distance));
  }
}

Fitter::Fitter(const BodyModel& model, FitOptions options) : model_(model), options_(std::move(options)) {
  validateFitOptions(options_, model_);
}

FitResult Fitter::fit(const FitInput& scan_input, const ProgressCallback& progress) const {
  validateInput(model_, scan_input);
  FitResult result;
  FitInput filtered;  // outliers mode: the scan without its isolated points
  if (options_.outliers) {
    filtered = withoutIsolatedPoints(scan_input, options_.outliers_isolation_k, options_.outliers_isolation_factor,
                                     result.isolated_points);
  }
  const FitInput& input = options_.outliers ? filtered : scan_input;
  const Clock::time_point alignment_start = Clock::now();
  BodyParameters start = input.initial ? *input.initial : BodyParameters::restPose(model_);
  InitialAlignment alignment;
  if (!input.initial) {
    InitialAlignmentOptions alignment_options;
    alignment_options.num_rotations = options_.alignment_rotations;
    alignment_options.icp_iterations = options_.alignment_iterations;
    alignment_options.max_points = options_.alignment_points;
    alignment_options.fit_scale = options_.fit_scale;
    alignment_options.partial = options_.partial;
    alignment_options.outliers = options_.outliers;
    alignment_options.outliers_cutoff_factor = options_.outliers_cutoff_factor;
    alignment_options.outliers_min_cutoff = options_.outliers_min_cutoff;
    alignment = alignBodyToScan(model_, input.points, start, alignment_options);
    if (!options_.fit_scale && (alignment.height_ratio > 3.0 || alignment.height_ratio < 1.0 / 3.0)) {
      throw Error("fit: the scan is " + std::to_string(alignment.height_ratio) +
                  " times as tall as the model; give the scan in metres or enable fit_scale");
    }
    start = alignment.parameters;
  }
  const FitSetup setup(model_, options_, input);
  if (!input.initial && options_.alignment_trial_points > 0 && std::isfinite(alignment.reversed_score)) {
    const int points = options_.alignment_trial_points;
    const std::vector<FitStageOptions> trial = alignmentTrialStages(points);
    double best_score = std::numeric_limits<double>::infinity();
    for (const BodyParameters& candidate : {alignment.parameters, alignment.reversed}) {
      const double score = distanceScore(setup, runStages(setup, trial, candidate, {}, "", nullptr), points);
      if (score < best_score) {
        best_score = score;
        start = candidate;
      }
    }
  }
  result.alignment_seconds = secondsSince(alignment_start);

  result.parameters = runStages(setup, options_.stages, start, progress, "fitting: ", &result.stages);
  ForwardOptions no_blend_shapes;
  no_blend_shapes.use_pose_blend_shapes = false;  // as the fit evaluates the model
  result.mesh.vertices = evaluateBody(model_, result.parameters, no_blend_shapes).vertices;
  result.mesh.faces = model_.faces;
  MeshClosestPoint model_surface(result.mesh);
  std::vector<SurfacePoint> closest;
  model_surface.closestAll(scan_input.points, closest);
  result.residual_distances.resize(scan_input.points.rows());
  for (Eigen::Index i = 0; i < scan_input.points.rows(); ++i) {
    result.residual_distances[i] = std::sqrt(closest[i].squared_distance);
  }
  return result;
}

}  // namespace humanfit
