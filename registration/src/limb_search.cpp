// The discrete limb search (limb_search.h).
#include "humanfit/registration/limb_search.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "humanfit/bodymodel/pose_prior.h"
#include "humanfit/core/error.h"
#include "humanfit/core/internal/option_checks.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/core/parallel_for.h"
#include "geman_mcclure.h"

namespace humanfit {
namespace {

struct Limb {
  int root = -1, middle = -1;                // upperarm_l and lowerarm_l, thigh_l and calf_l, ...
  int mirror_root = -1, mirror_middle = -1;  // the other side's (upperarm_r and lowerarm_r, ...)
};

// The default rig's limbs the model has.
std::vector<Limb> modelLimbs(const BodyModel& model) {
  const auto index = [&](const std::string& name) {
    const auto found = std::find(model.joint_names.begin(), model.joint_names.end(), name);
    return found == model.joint_names.end() ? -1 : static_cast<int>(found - model.joint_names.begin());
  };
  std::vector<Limb> limbs;
  for (const auto& [side, other] : {std::pair<std::string, std::string>{"l", "r"}, {"r", "l"}}) {
    for (const auto& [root, middle] :
         {std::pair<std::string, std::string>{"upperarm_", "lowerarm_"}, {"thigh_", "calf_"}}) {
      const Limb limb{index(root + side), index(middle + side), index(root + other), index(middle + other)};
      if (limb.root >= 0 && limb.middle >= 0) limbs.push_back(limb);
    }
  }
  return limbs;
}

// `count` unit vectors spread evenly over the sphere (a Fibonacci lattice).
std::vector<Eigen::Vector3d> sphereDirections(int count) {
  std::vector<Eigen::Vector3d> directions;
  const double golden_angle = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / count;
    const double radius = std::sqrt(std::max(0.0, 1.0 - z * z));
    directions.emplace_back(radius * std::cos(golden_angle * i), radius * std::sin(golden_angle * i), z);
  }
  return directions;
}

// The middle joint's bends a candidate tries: as fitted (nullopt), then `count` flexions spread
// evenly over the joint's limits along its hinge frame's flexion axis (the first column),
// from the straightest to the most bent.
std::vector<std::optional<Eigen::Vector3d>> middleBends(const JointLimits& limits, int middle, int count) {
  std::vector<std::optional<Eigen::Vector3d>> bends{std::nullopt};
  const double lower = limits.lower()[3 * middle], upper = limits.upper()[3 * middle];
  const Eigen::Vector3d flexion_axis = limits.frames()[middle].col(0);
  for (int b = 0; b < count; ++b) {
    const double t = count == 1 ? 0.0 : static_cast<double>(b) / (count - 1);
    bends.emplace_back((lower + t * (upper - lower)) * flexion_axis);
  }
  return bends;
}

// A joint's rotation mirrored across the body's sagittal plane (x -> -x): R' = M R M with
// M = diag(-1, 1, 1), whose axis-angle vector is -M w = (w_x, -w_y, -w_z).
Eigen::Vector3d mirrored(const Eigen::Vector3d& rotation) { return {rotation.x(), -rotation.y(), -rotation.z()}; }

// The two-sided vertex score of limb_search.h for one body.
class VertexScore {
 public:
  VertexScore(const Points& scan, const LimbSearchOptions& options)
      : scan_tree_(scan), scan_sample_(evenlyStridedRows(scan, options.score_points)), options_(options) {}

  double operator()(const BodyModel& model, const BodyParameters& parameters) const {
    ForwardOptions forward;
    forward.use_pose_blend_shapes = false;
    const TriangleMesh body = posedMesh(model, parameters, forward);
    const KdTree body_tree(body.vertices);
    double scan_side = 0.0;
    for (Eigen::Index i = 0; i < scan_sample_.rows(); ++i) {
      double squared = 0.0;
      body_tree.nearest(scan_sample_.row(i).transpose(), &squared);
      scan_side += gemanMcClure(squared, options_.sigma);
    }
    const Points body_sample = evenlyStridedRows(body.vertices, options_.score_vertices);
    double body_side = 0.0;
    for (Eigen::Index j = 0; j < body_sample.rows(); ++j) {
      double squared = 0.0;
      scan_tree_.nearest(body_sample.row(j).transpose(), &squared);
      body_side += gemanMcClure(squared, options_.sigma);
    }
    return scan_side / scan_sample_.rows() + body_side / body_sample.rows();
  }

 private:
  KdTree scan_tree_;
  Points scan_sample_;
  const LimbSearchOptions& options_;
};

}  // namespace

void validateLimbSearchOptions(const LimbSearchOptions& options) {
  const std::string name = "LimbSearchOptions";
  option_checks::requireAtLeast(name, "directions", options.directions, 1);
  option_checks::requireAtLeast(name, "score_points", options.score_points, 1);
  option_checks::requireAtLeast(name, "score_vertices", options.score_vertices, 1);
  option_checks::requirePositive(name, "sigma", options.sigma);
  option_checks::requireAtLeast(name, "per_limb", options.per_limb, 1);
  option_checks::requireAtLeast(name, "bends", options.bends, 1);
  option_checks::requireAtLeast(name, "num_threads", options.num_threads, 1);
}

std::vector<LimbCandidate> limbCandidates(const BodyModel& model, const Points& scan, const BodyParameters& fitted,
                                          const LimbSearchOptions& options) {
  validateLimbSearchOptions(options);
  if (scan.rows() == 0) throw Error("limb search: the scan has no points");
  if (fitted.pose.size() != 3 * model.numJoints()) {
    throw Error("limb search: the pose has " + std::to_string(fitted.pose.size()) + " values; the model needs " +
                std::to_string(3 * model.numJoints()));
  }
  const VertexScore score(scan, options);
  const JointLimits limits = defaultJointLimits(model);
  const Points rest_joints = evaluateBody(model, fitted, ForwardOptions{false, false}).rest_joints;
  const std::vector<Eigen::Vector3d> directions = sphereDirections(options.directions);

  std::vector<LimbCandidate> candidates;
  for (const Limb& limb : modelLimbs(model)) {
    const Eigen::Vector3d bone = (rest_joints.row(limb.middle) - rest_joints.row(limb.root)).transpose();
    const std::vector<std::optional<Eigen::Vector3d>> bends = middleBends(limits, limb.middle, options.bends);
    std::vector<LimbCandidate> limb_candidates;
    for (const Eigen::Vector3d& direction : directions) {
      const Eigen::AngleAxisd turn(Eigen::Quaterniond::FromTwoVectors(bone, direction));
      for (const std::optional<Eigen::Vector3d>& bend : bends) {
        LimbCandidate candidate{model.joint_names[limb.root], "turned", fitted, 0.0};
        candidate.parameters.pose.segment<3>(3 * limb.root) = turn.angle() * turn.axis();
        if (bend) candidate.parameters.pose.segment<3>(3 * limb.middle) = *bend;
        candidate.parameters.pose = limits.clamp(candidate.parameters.pose);
        limb_candidates.push_back(std::move(candidate));
      }
    }
    parallelFor(
        static_cast<int>(limb_candidates.size()), 8,
        [&](int begin, int end) {
          for (int c = begin; c < end; ++c) limb_candidates[c].score = score(model, limb_candidates[c].parameters);
        },
        options.num_threads);
    const std::size_t kept = std::min<std::size_t>(options.per_limb, limb_candidates.size());
    std::partial_sort(limb_candidates.begin(), limb_candidates.begin() + kept, limb_candidates.end(),
                      [](const LimbCandidate& a, const LimbCandidate& b) { return a.score < b.score; });
    candidates.insert(candidates.end(), std::make_move_iterator(limb_candidates.begin()),
                      std::make_move_iterator(limb_candidates.begin() + kept));
    std::optional<LimbCandidate> best_bent;
    for (const std::optional<Eigen::Vector3d>& bend : bends) {
      if (!bend) continue;
      LimbCandidate candidate{model.joint_names[limb.root], "bent", fitted, 0.0};
      candidate.parameters.pose.segment<3>(3 * limb.middle) = *bend;
      candidate.parameters.pose = limits.clamp(candidate.parameters.pose);
      candidate.score = score(model, candidate.parameters);
      if (!best_bent || candidate.score < best_bent->score) best_bent = std::move(candidate);
    }
    if (best_bent) candidates.push_back(std::move(*best_bent));
    if (limb.mirror_root >= 0 && limb.mirror_middle >= 0) {
      LimbCandidate candidate{model.joint_names[limb.root], "mirrored", fitted, 0.0};
      Eigen::VectorXd& pose = candidate.parameters.pose;
      pose.segment<3>(3 * limb.root) = mirrored(fitted.pose.segment<3>(3 * limb.mirror_root));
      pose.segment<3>(3 * limb.middle) = mirrored(fitted.pose.segment<3>(3 * limb.mirror_middle));
      pose = limits.clamp(pose);
      candidate.score = score(model, candidate.parameters);
      candidates.push_back(std::move(candidate));
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const LimbCandidate& a, const LimbCandidate& b) { return a.score < b.score; });
  return candidates;
}

}  // namespace humanfit
