#include "makehuman_joint_regressor.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/LU>

#include "humanfit/core/error.h"
#include "humanfit/core/parallel_for.h"
#include "makehuman_shape_space.h"

namespace humanfit {
namespace makehuman {
namespace {

// Skin vertex positions of body `s` for the vertices `indices`: |indices| by 3.
Eigen::MatrixXd gatherVertices(const Eigen::MatrixXf& bodies, Eigen::Index s, const std::vector<int>& indices) {
  Eigen::MatrixXd positions(static_cast<Eigen::Index>(indices.size()), 3);
  for (std::size_t k = 0; k < indices.size(); ++k) {
    for (int c = 0; c < 3; ++c) positions(k, c) = bodies(s, 3 * indices[k] + c);
  }
  return positions;
}

// Per body, the mean of the vertices `indices`: #bodies by 3.
Eigen::MatrixXd meanOfVertices(const Eigen::MatrixXf& bodies, const std::vector<int>& indices) {
  Eigen::MatrixXd means(bodies.rows(), 3);
  for (Eigen::Index s = 0; s < bodies.rows(); ++s) {
    means.row(s) = gatherVertices(bodies, s, indices).colwise().mean();
  }
  return means;
}

// Columns `joint` (3 coordinates) of a #bodies by 3#J joint matrix: #bodies by 3.
Eigen::MatrixXd jointColumns(const Eigen::MatrixXd& joints, int joint) { return joints.middleCols(3 * joint, 3); }

// Affine non-negative weights over `candidates` that best reproduce `targets` (#bodies by 3)
// from the bodies' candidate vertices, the same weights for x, y and z. Because the
// weights sum to one, sum_k r_k v_k - t = sum_k r_k (v_k - t), so the least-squares
// matrix is built from offsets to the target: well conditioned (centimetres, not the
// metres common to all columns) and with a zero right-hand side.
Eigen::VectorXd fitWeights(const Eigen::MatrixXf& bodies, const Eigen::MatrixXd& targets,
                           const std::vector<int>& candidates, int start) {
  const Eigen::Index count = bodies.rows();
  const Eigen::Index size = static_cast<Eigen::Index>(candidates.size());
  Eigen::MatrixXd offsets(3 * count, size);
  for (Eigen::Index s = 0; s < count; ++s) {
    const Eigen::MatrixXd positions = gatherVertices(bodies, s, candidates);
    for (int c = 0; c < 3; ++c) {
      offsets.row(3 * s + c) = (positions.col(c).array() - targets(s, c)).transpose();
    }
  }
  const Eigen::MatrixXd gram = offsets.transpose() * offsets;
  return solveNonNegativeAffineLeastSquares(gram, Eigen::VectorXd::Zero(size), start);
}

// Drops weights below `threshold` and renormalises the rest to sum one.
void pruneWeights(Eigen::VectorXd& weights, double threshold) {
  for (Eigen::Index k = 0; k < weights.size(); ++k) {
    if (weights(k) < threshold) weights(k) = 0.0;
  }
  weights /= weights.sum();
}

struct ErrorStatistics {
  double mean = 0;
  double max = 0;
};

ErrorStatistics regressionErrors(const Eigen::MatrixXf& bodies, const Eigen::MatrixXd& targets,
                                 const std::vector<int>& candidates, const Eigen::VectorXd& weights) {
  ErrorStatistics statistics;
  for (Eigen::Index s = 0; s < bodies.rows(); ++s) {
    const Eigen::RowVector3d position = weights.transpose() * gatherVertices(bodies, s, candidates);
    const double error = (position - targets.row(s)).norm();
    statistics.mean += error;
    statistics.max = std::max(statistics.max, error);
  }
  if (bodies.rows() > 0) statistics.mean /= static_cast<double>(bodies.rows());
  return statistics;
}

// The `count` vertices of `pool` nearest to `point` in the mean body, nearest first.
std::vector<int> nearestVertices(const std::vector<int>& pool, const Eigen::VectorXd& mean_body,
                                 const Eigen::Vector3d& point, int count) {
  std::vector<std::pair<double, int>> by_distance;
  for (const int vertex : pool) {
    by_distance.emplace_back((mean_body.segment<3>(3 * vertex) - point).squaredNorm(), vertex);
  }
  std::sort(by_distance.begin(), by_distance.end());
  std::vector<int> nearest;
  for (std::size_t k = 0; k < by_distance.size() && static_cast<int>(k) < count; ++k) {
    nearest.push_back(by_distance[k].second);
  }
  return nearest;
}

struct JointFit {
  std::vector<int> vertices;
  Eigen::VectorXd weights;
  JointRegressorError error;
};

}  // namespace

Eigen::VectorXd solveNonNegativeAffineLeastSquares(const Eigen::MatrixXd& gram, const Eigen::VectorXd& rhs, int start) {
  const int size = static_cast<int>(gram.rows());
  if (size == 0 || gram.cols() != size || rhs.size() != size || start < 0 || start >= size) {
    throw Error(
        "solveNonNegativeAffineLeastSquares: expected a square Gram matrix, a matching right-hand "
        "side and a start index inside it");
  }
  // A tiny ridge keeps every equality-constrained subproblem non-singular (neighbouring
  // vertices move almost identically across bodies).
  const double scale = std::max(gram.diagonal().maxCoeff(), 1e-300);
  const Eigen::MatrixXd regularised = gram + 1e-12 * scale * Eigen::MatrixXd::Identity(size, size);
  const double tolerance = 1e-12 * scale;

  Eigen::VectorXd weights = Eigen::VectorXd::Zero(size);
  weights(start) = 1.0;
  std::vector<int> active = {start};  // the free ("passive") set: weights allowed > 0
  const int max_iterations = 20 * size + 100;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    // Minimiser on the free set under sum = 1: [G_FF 1; 1^T 0] [z; nu] = [h_F; 1].
    const int free_count = static_cast<int>(active.size());
    Eigen::MatrixXd system = Eigen::MatrixXd::Zero(free_count + 1, free_count + 1);
    Eigen::VectorXd right(free_count + 1);
    for (int a = 0; a < free_count; ++a) {
      for (int b = 0; b < free_count; ++b) system(a, b) = regularised(active[a], active[b]);
      system(a, free_count) = system(free_count, a) = 1.0;
      right(a) = rhs(active[a]);
    }
    right(free_count) = 1.0;
    const Eigen::VectorXd solution = system.partialPivLu().solve(right);
    const Eigen::VectorXd z = solution.head(free_count);
    const double multiplier = solution(free_count);

    if (z.minCoeff() > 0.0) {
      for (int a = 0; a < free_count; ++a) weights(active[a]) = z(a);
      // Lagrange multipliers of the bounds: lambda = G r - h + nu 1; optimal when every
      // bound variable has lambda >= 0, otherwise free the most negative one.
      const Eigen::VectorXd lambda = regularised * weights - rhs + Eigen::VectorXd::Constant(size, multiplier);
      int entering = -1;
      double most_negative = -tolerance;
      for (int k = 0; k < size; ++k) {
        if (std::find(active.begin(), active.end(), k) != active.end()) continue;
        if (lambda(k) < most_negative) {
          most_negative = lambda(k);
          entering = k;
        }
      }
      if (entering < 0) break;
      active.push_back(entering);
      continue;
    }
    // Step from the current weights towards z until the first weight reaches zero (the
    // blocking one), then bind it, and any other that reached zero, to its bound.
    double step = 1.0;
    int blocking = -1;
    for (int a = 0; a < free_count; ++a) {
      const double current = weights(active[a]);
      if (z(a) <= 0.0 && current / (current - z(a)) < step) {
        step = current / (current - z(a));
        blocking = a;
      }
    }
    for (int a = 0; a < free_count; ++a) weights(active[a]) += step * (z(a) - weights(active[a]));
    std::vector<int> still_free;
    for (int a = 0; a < free_count; ++a) {
      if (a != blocking && weights(active[a]) > 0.0) {
        still_free.push_back(active[a]);
      } else {
        weights(active[a]) = 0.0;
      }
    }
    if (still_free.empty()) {  // cannot happen for a convex combination; stay feasible
      weights.setZero();
      weights(start) = 1.0;
      break;
    }
    active = still_free;
  }
  weights = weights.cwiseMax(0.0);
  return weights / weights.sum();
}

JointRegressorFit fitJointRegressor(const Eigen::MatrixXf& training_bodies, const Eigen::MatrixXd& training_joints,
                                    const Eigen::MatrixXf& held_out_bodies, const Eigen::MatrixXd& held_out_joints,
                                    const SparseMatrixRowMajor& skinning_weights, const std::vector<int>& parents,
                                    const std::vector<std::string>& joint_names, const JointRegressorOptions& options,
                                    const ProgressCallback& progress) {
  const int num_joints = static_cast<int>(parents.size());
  const int num_vertices = static_cast<int>(skinning_weights.rows());
  if (training_bodies.cols() != 3 * num_vertices || held_out_bodies.cols() != 3 * num_vertices ||
      training_joints.cols() != 3 * num_joints || held_out_joints.cols() != 3 * num_joints ||
      training_joints.rows() != training_bodies.rows() || held_out_joints.rows() != held_out_bodies.rows() ||
      static_cast<int>(joint_names.size()) != num_joints || skinning_weights.cols() != num_joints) {
    throw Error("fitJointRegressor: inconsistent sizes of bodies, joints and skinning weights");
  }
  // Vertices, and their weights, of each joint's bone.
  std::vector<std::vector<int>> bone_vertices(num_joints);
  std::vector<std::vector<double>> bone_vertex_weight(num_joints, std::vector<double>(num_vertices, 0.0));
  for (int vertex = 0; vertex < num_vertices; ++vertex) {
    for (SparseMatrixRowMajor::InnerIterator it(skinning_weights, vertex); it; ++it) {
      if (it.value() <= 0.0) continue;
      bone_vertices[it.col()].push_back(vertex);
      bone_vertex_weight[it.col()][vertex] = it.value();
    }
  }
  std::vector<std::vector<int>> children(num_joints);
  for (int joint = 1; joint < num_joints; ++joint) children[parents[joint]].push_back(joint);
  const Eigen::VectorXd mean_body = meanOfRows(training_bodies);

  std::vector<JointFit> fits(num_joints);
  int done = 0;
  parallelFor(num_joints, 1, [&](int begin, int end) {
    for (int joint = begin; joint < end; ++joint) {
      // The skin around a joint is weighted by its bone and its parent's bone (the root
      // has no parent bone: its children's).
      std::vector<int> neighbours = parents[joint] >= 0 ? std::vector<int>{parents[joint]} : children[joint];
      std::vector<int> pool = bone_vertices[joint];
      for (const int other : neighbours)
        pool.insert(pool.end(), bone_vertices[other].begin(), bone_vertices[other].end());
      std::sort(pool.begin(), pool.end());
      pool.erase(std::unique(pool.begin(), pool.end()), pool.end());

      JointFit& fit = fits[joint];
      const Eigen::MatrixXd cube_training = jointColumns(training_joints, joint);
      const Eigen::Vector3d mean_joint = cube_training.colwise().mean().transpose();
      const Eigen::MatrixXd cube_held_out = jointColumns(held_out_joints, joint);
      ErrorStatistics training;
      ErrorStatistics held_out;
      for (const int num_candidates : {options.num_candidates, options.wide_num_candidates}) {
        fit.vertices = nearestVertices(pool, mean_body, mean_joint, num_candidates);
        if (fit.vertices.empty()) {
          throw Error("joint '" + joint_names[joint] + "' has no skin vertex weighted by its bone or its neighbours");
        }
        fit.weights = fitWeights(training_bodies, cube_training, fit.vertices, 0);
        pruneWeights(fit.weights, options.prune_weight);
        training = regressionErrors(training_bodies, cube_training, fit.vertices, fit.weights);
        held_out = regressionErrors(held_out_bodies, cube_held_out, fit.vertices, fit.weights);
        if (training.mean <= options.unstable_error && held_out.mean <= options.unstable_error) break;
      }
      fit.error.target_definition = "joint cube";

      // Some rig joints are not a stable function of the skin: the targets move the knee
      // cubes by up to ~3 cm, and the spine cubes by 1 to 2 cm, relative to the nearby
      // skin across bodies, and a non-negative regressor cannot follow them (a signed one
      // could, with weights of +-30 that would amplify any scan noise). Where even the
      // wide candidate set leaves a mean error above `unstable_error`, the joint is
      // redefined as the centre of the skin ring where its bone's and its parent's
      // weights overlap (the skin that bends at the joint), a linear function of the skin
      // that the regressor can reproduce, and fitted to that. The rig's cube is then
      // given up for a position the skin determines, which is what a model fitted to
      // scans needs.
      const bool unstable = training.mean > options.unstable_error || held_out.mean > options.unstable_error;
      std::vector<int> ring;
      if (unstable && parents[joint] >= 0) {
        for (const int vertex : bone_vertices[joint]) {
          if (bone_vertex_weight[joint][vertex] >= options.ring_weight &&
              bone_vertex_weight[parents[joint]][vertex] >= options.ring_weight) {
            ring.push_back(vertex);
          }
        }
      }
      if (!ring.empty()) {
        const Eigen::MatrixXd ring_training = meanOfVertices(training_bodies, ring);
        const Eigen::Vector3d ring_centre = ring_training.colwise().mean().transpose();
        fit.vertices = nearestVertices(pool, mean_body, ring_centre, options.num_candidates);
        for (const int vertex : ring) {
          if (std::find(fit.vertices.begin(), fit.vertices.end(), vertex) == fit.vertices.end()) {
            fit.vertices.push_back(vertex);
          }
        }
        fit.weights = fitWeights(training_bodies, ring_training, fit.vertices, 0);
        pruneWeights(fit.weights, options.prune_weight);
        held_out = regressionErrors(held_out_bodies, meanOfVertices(held_out_bodies, ring), fit.vertices, fit.weights);
        fit.error.target_definition = "skin ring";
      }
      fit.error.joint_name = joint_names[joint];
      fit.error.mean_error = held_out.mean;
      fit.error.max_error = held_out.max;
      if (begin == 0 && progress) progress("fitting the joint regressor", static_cast<double>(++done) / end);
    }
  });

  JointRegressorFit result;
  std::vector<Eigen::Triplet<double>> triplets;
  for (int joint = 0; joint < num_joints; ++joint) {
    const JointFit& fit = fits[joint];
    for (std::size_t k = 0; k < fit.vertices.size(); ++k) {
      if (fit.weights(k) > 0.0) triplets.emplace_back(joint, fit.vertices[k], fit.weights(k));
    }
    result.errors.push_back(fit.error);
  }
  result.regressor.resize(num_joints, num_vertices);
  result.regressor.setFromTriplets(triplets.begin(), triplets.end());
  return result;
}

}  // namespace makehuman
}  // namespace humanfit
