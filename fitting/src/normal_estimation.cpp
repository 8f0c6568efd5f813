#include "humanfit/fitting/normal_estimation.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <thread>

#include "humanfit/core/error.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/core/parallel_for.h"
#include "humanfit/fitting/internal/spatial_order.h"
#include "humanfit/fitting/lms_plane_fit.h"
#include "humanfit/fitting/plane_fit.h"

namespace humanfit {
namespace {

using LocalPoints = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

// Noise scales are floored at this fraction of sigma_loc, so that exact data (zero MAD)
// does not divide by zero.
constexpr double kNoiseFloor = 1e-6;
// IRLS steps of a consensus pass (NormalEstimationOptions::consensus_passes): its
// neighbourhoods are nearly outlier-free, so one step from the PCA start suffices.
constexpr int kConsensusIterations = 1;
// Candidate sigma_loc factors of adaptive_scales.
constexpr double kAdaptiveFactors[] = {0.5, 0.7, 1.0};

struct PointFit {
  PlaneFit plane;
  double sigma_noise = 0.0;
};

// Per-thread buffers of the per-point fits, allocated once per thread and reused for
// every point (#N the neighbourhood size), so the hot loop does not touch the heap.
struct Workspace {
  std::vector<int> indices;               // #N neighbour indices (into the spatially ordered points)
  std::vector<double> squared_distances;  // #N
  LocalPoints local;                      // #N by 3 neighbours relative to the query point
  Eigen::VectorXd localization;           // #N localisation weights
  Eigen::VectorXd weights;                // #N weights of the current fit
  Eigen::VectorXd residuals;              // #N signed distances to the current plane
  Eigen::VectorXd best_weights;           // #N adaptive_scales: the weights of the best candidate
  std::vector<double> scratch;            // median absolute deviation
  std::mt19937 random;                    // lms sampler, re-seeded per point
};

// MLS denoising: the weighted least-squares quadric height field
// h(u, v) = a u^2 + b u v + c v^2 + d u + e v + f over the fitted plane (u, v along its
// eigenvectors), evaluated at the reference point's (u, v). A plane alone would sit at
// the neighbourhood's weighted centroid, inside a convex surface by about the sagitta.
// Returns the projection in local coordinates; the plane projection when the quadric is
// ill-posed (too few weighted points).
Eigen::Vector3d projectOnLocalQuadric(const LocalPoints& local, const PointFit& fit, const Eigen::VectorXd& weights) {
  const Eigen::Vector3d& n = fit.plane.normal;
  const Eigen::Vector3d u_axis = n.unitOrthogonal();
  const Eigen::Vector3d v_axis = n.cross(u_axis);
  const Eigen::Vector3d plane_projection = n * fit.plane.centroid.dot(n);
  Eigen::Matrix<double, 6, 6> normal_matrix = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> right_side = Eigen::Matrix<double, 6, 1>::Zero();
  int weighted = 0;
  for (Eigen::Index j = 0; j < local.rows(); ++j) {
    if (!(weights[j] > 0.0)) continue;
    ++weighted;
    const Eigen::Vector3d d = local.row(j).transpose() - fit.plane.centroid;
    const double u = d.dot(u_axis), v = d.dot(v_axis), h = d.dot(n);
    Eigen::Matrix<double, 6, 1> basis;
    basis << u * u, u * v, v * v, u, v, 1.0;
    normal_matrix.noalias() += weights[j] * basis * basis.transpose();
    right_side.noalias() += weights[j] * h * basis;
  }
  if (weighted < 10) return plane_projection;
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> solver(normal_matrix);
  if (solver.info() != Eigen::Success || !(solver.rcond() > 1e-12)) return plane_projection;
  const Eigen::Matrix<double, 6, 1> coefficients = solver.solve(right_side);
  const Eigen::Vector3d d = -fit.plane.centroid;  // the reference point (origin) from the centroid
  const double u = d.dot(u_axis), v = d.dot(v_axis);
  Eigen::Matrix<double, 6, 1> basis;
  basis << u * u, u * v, v * v, u, v, 1.0;
  const Eigen::Vector3d projection = fit.plane.centroid + u * u_axis + v * v_axis + basis.dot(coefficients) * n;
  return projection.allFinite() ? projection : plane_projection;
}

void validate(const Points& points, const NormalEstimationOptions& options) {
  validateNormalEstimationOptions(options);
  if (points.rows() == 0) throw Error("normal estimation: the point cloud is empty");
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    if (!points.row(i).allFinite()) {
      throw Error("normal estimation: point " + std::to_string(i) + " has a non-finite coordinate (" +
                  std::to_string(points(i, 0)) + ", " + std::to_string(points(i, 1)) + ", " +
                  std::to_string(points(i, 2)) + ")");
    }
  }
  const int minimum = options.radius > 0.0 ? 3 : options.k;
  if (points.rows() < minimum) {
    throw Error("normal estimation: the cloud has " + std::to_string(points.rows()) + " points, fewer than " +
                (options.radius > 0.0 ? std::string("the 3 a plane needs") : "k = " + std::to_string(options.k)));
  }
}

// w_j = exp(-|q_j - reference|^2 / (2 sigma_loc^2)) into weights (#N).
void localizationWeights(const LocalPoints& local, const Eigen::Vector3d& reference, double sigma_loc,
                         Eigen::VectorXd& weights) {
  const double scale = -0.5 / (sigma_loc * sigma_loc);
  weights.resize(local.rows());
  for (Eigen::Index j = 0; j < local.rows(); ++j) {
    weights[j] = std::exp((local.row(j) - reference.transpose()).squaredNorm() * scale);
  }
}

double noiseScale(const NormalEstimationOptions& options, Workspace& workspace, double sigma_loc) {
  if (options.noise_scale > 0.0) return options.noise_scale;
  return std::max(medianAbsoluteDeviationScale(workspace.residuals, workspace.scratch), kNoiseFloor * sigma_loc);
}

void planeResiduals(const LocalPoints& local, const PlaneFit& plane, Eigen::VectorXd& residuals) {
  residuals.resize(local.rows());
  const double offset = plane.centroid.dot(plane.normal);
  for (Eigen::Index j = 0; j < local.rows(); ++j) {
    residuals[j] =
        local(j, 0) * plane.normal.x() + local(j, 1) * plane.normal.y() + local(j, 2) * plane.normal.z() - offset;
  }
}

// PCA start, then robust_iterations IRLS steps (normal_estimation.h), on workspace.local.
// Leaves the final fit's weights in workspace.weights.
PointFit fitRobust(Workspace& workspace, double sigma_loc, const NormalEstimationOptions& options) {
  const LocalPoints& local = workspace.local;
  Eigen::VectorXd& weights = workspace.weights;
  localizationWeights(local, Eigen::Vector3d::Zero(), sigma_loc, workspace.localization);
  weights = workspace.localization;
  PointFit fit;
  fit.plane = fitWeightedPlane(local, weights);
  planeResiduals(local, fit.plane, workspace.residuals);
  fit.sigma_noise = noiseScale(options, workspace, sigma_loc);
  if (options.method == NormalMethod::Pca) return fit;
  for (int iteration = 0; iteration < options.robust_iterations; ++iteration) {
    if (options.recenter) {
      // The reference point moves to the projection of the input point (the origin).
      const Eigen::Vector3d reference = fit.plane.normal * fit.plane.centroid.dot(fit.plane.normal);
      localizationWeights(local, reference, sigma_loc, workspace.localization);
    }
    const RobustLoss loss = makeRobustLoss(options.loss, fit.sigma_noise);
    double total = 0.0;
    for (Eigen::Index j = 0; j < local.rows(); ++j) {
      weights[j] = workspace.localization[j] * loss.weight(workspace.residuals[j]);
      total += weights[j];
    }
    if (!(total > 0.0)) break;  // every point rejected (Tukey): keep the last plane
    fit.plane = fitWeightedPlane(local, weights);
    planeResiduals(local, fit.plane, workspace.residuals);
    fit.sigma_noise = noiseScale(options, workspace, sigma_loc);
  }
  return fit;
}

PointFit fitAtScale(Workspace& workspace, double sigma_loc, const NormalEstimationOptions& options) {
  if (options.method != NormalMethod::Lms) return fitRobust(workspace, sigma_loc, options);
  LmsPlaneOptions lms;
  lms.num_samples = options.lms_samples;
  lms.inlier_threshold = options.inlier_threshold;
  lms.noise_scale = options.noise_scale;
  lms.noise_floor = kNoiseFloor * sigma_loc;
  localizationWeights(workspace.local, Eigen::Vector3d::Zero(), sigma_loc, workspace.localization);
  const LmsPlaneFit region = fitLmsPlane(workspace.local, workspace.localization, lms, workspace.random);
  workspace.weights = region.weights;
  return {region.plane, region.sigma_noise};
}

// The fit of one point: at the default scale, or the best of the adaptive candidates.
// Leaves the chosen fit's weights in workspace.weights.
PointFit fitPoint(Workspace& workspace, double default_sigma_loc, const NormalEstimationOptions& options) {
  if (!options.adaptive_scales) return fitAtScale(workspace, default_sigma_loc, options);
  PointFit best;
  double best_goodness = 0.0;
  bool first = true;
  for (double factor : kAdaptiveFactors) {
    const PointFit candidate = fitAtScale(workspace, factor * default_sigma_loc, options);
    const double goodness = candidate.plane.eigenvalues[0] / std::max(candidate.plane.eigenvalues[1], 1e-300);
    if (first || goodness < best_goodness) {
      best = candidate, best_goodness = goodness, first = false;
      workspace.best_weights = workspace.weights;
    }
  }
  workspace.weights.swap(workspace.best_weights);
  return best;
}

// The estimation of every point's fit, in steps: the spatial index (constructor), passes
// over all points (runPass), the consensus flags between passes (flagInliersOfLastPass)
// and the summary (finish).
class NormalEstimator {
 public:
  // Builds the points in spatial (Morton) order and the k-d tree over them: consecutive
  // queries and the tree's leaves then touch nearby memory. Position p of the order is
  // point order_[p].
  NormalEstimator(const Points& points, const NormalEstimationOptions& options)
      : options_(options),
        n_(static_cast<int>(points.rows())),
        order_(mortonOrder(points)),
        ordered_(orderedRows(points, order_)),
        tree_(ordered_),
        k_(std::min(options.k, n_)),
        neighbor_count_(n_),
        fallback_(n_, 0),
        residual_in_sigmas_(n_, 0.0) {
    consensus_options_ = options;
    consensus_options_.robust_iterations = std::min(options.robust_iterations, kConsensusIterations);
    result_.normals.resize(n_, 3);
    result_.confidence.resize(n_);
    result_.inlier.resize(n_);
    result_.noise_scale.resize(n_);
    if (options.denoise) result_.denoised.resize(n_, 3);
  }

  // Fits every point, on options.num_threads threads (0: all cores). Chunks of the spatial
  // order are claimed by the threads one after the other (no barrier per block, where the
  // threads that finish first would wait on a loaded machine); the calling thread reports
  // progress between its chunks.
  void runPass(const std::string& stage, const ProgressCallback& progress) {
    constexpr int kChunk = 256;
    std::atomic<int> num_done{0};
    int last_reported = 0;  // by thread 0
    const int hardware = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
    std::vector<Workspace> workspaces(options_.num_threads > 0 ? options_.num_threads : hardware);
    parallelForClaimingChunks(
        n_, kChunk,
        [&](int thread, int begin, int end) {
          for (int position = begin; position < end; ++position) estimateAt(position, workspaces[thread]);
          const int done = num_done.fetch_add(end - begin) + end - begin;
          if (progress && thread == 0 && done < n_ && done - last_reported >= n_ / 100) {
            progress(stage, static_cast<double>(done) / n_);
            last_reported = done;
          }
        },
        options_.num_threads);
    if (progress) progress(stage, 1.0);
  }

  // Consensus passes (NormalEstimationOptions::consensus_passes): the points the next pass
  // keeps as neighbours (by position in the spatial order), those within
  // consensus_threshold noise scales of their own plane in the last pass.
  void flagInliersOfLastPass() {
    flagged_inliers_.resize(n_);
    for (int position = 0; position < n_; ++position) {
      flagged_inliers_[position] = residual_in_sigmas_[order_[position]] <= options_.consensus_threshold;
    }
  }

  // The result with its summary; `seconds` the time taken.
  NormalEstimationResult finish(double seconds) {
    NormalEstimationSummary& summary = result_.summary;
    summary.num_points = n_;
    summary.method = options_.method;
    double total_neighbors = 0.0;
    for (int i = 0; i < n_; ++i) total_neighbors += neighbor_count_[i];
    summary.mean_neighbors = total_neighbors / n_;
    summary.num_radius_fallbacks = static_cast<int>(std::count(fallback_.begin(), fallback_.end(), 1));
    summary.num_inliers = static_cast<int>(result_.inlier.count());
    summary.mean_confidence = result_.confidence.mean();
    std::vector<double> scales(result_.noise_scale.data(), result_.noise_scale.data() + n_);
    std::nth_element(scales.begin(), scales.begin() + n_ / 2, scales.end());
    summary.median_noise_scale = scales[n_ / 2];
    summary.seconds = seconds;
    return std::move(result_);
  }

 private:
  static Points orderedRows(const Points& points, const std::vector<int>& order) {
    Points ordered(points.rows(), 3);
    for (std::size_t position = 0; position < order.size(); ++position) {
      ordered.row(static_cast<Eigen::Index>(position)) = points.row(order[position]);
    }
    return ordered;
  }

  // The neighbours of the point at `position` of the spatial order into workspace.local
  // (relative to the point), without the flagged outliers in a consensus pass; returns
  // sigma_loc.
  double gatherNeighborhood(int position, Workspace& workspace) {
    std::vector<int>& indices = workspace.indices;
    std::vector<double>& squared_distances = workspace.squared_distances;
    const int i = order_[position];
    const Eigen::Vector3d query = ordered_.row(position).transpose();
    bool use_k_nearest = options_.radius == 0.0;
    if (!use_k_nearest) {
      tree_.radiusSearch(query, options_.radius, indices, squared_distances);
      if (indices.size() < 3) use_k_nearest = true, fallback_[i] = 1;
    }
    if (use_k_nearest) {
      indices.resize(k_);
      squared_distances.resize(k_);
      tree_.kNearest(query, k_, indices.data(), squared_distances.data());
    }
    double sigma_loc = options_.localization_scale;
    if (sigma_loc == 0.0) {
      sigma_loc = use_k_nearest ? std::sqrt(squared_distances.back()) : options_.radius;
      if (!(sigma_loc > 0.0)) sigma_loc = 1.0;  // all neighbours coincide: any scale gives the same weights
    }
    if (!flagged_inliers_.empty()) {  // consensus pass: drop the neighbours flagged as outliers
      int kept = 0;
      for (int index : indices) kept += flagged_inliers_[index];
      if (kept >= 3) {
        indices.erase(
            std::remove_if(indices.begin(), indices.end(), [&](int index) { return !flagged_inliers_[index]; }),
            indices.end());
      }
    }
    const int count = static_cast<int>(indices.size());
    LocalPoints& local = workspace.local;
    local.resize(count, 3);
    for (int j = 0; j < count; ++j) local.row(j) = ordered_.row(indices[j]) - query.transpose();
    return sigma_loc;
  }

  // The fit of the point at `position` of the spatial order, with the calling thread's buffers.
  void estimateAt(int position, Workspace& workspace) {
    const int i = order_[position];
    const double sigma_loc = gatherNeighborhood(position, workspace);
    // The sampler's seed depends on the point only, so results do not depend on threads.
    if (options_.method == NormalMethod::Lms)
      workspace.random.seed(options_.seed * 2654435761u + static_cast<unsigned>(i));
    const bool consensus_pass = !flagged_inliers_.empty();
    const PointFit fit = fitPoint(workspace, sigma_loc, consensus_pass ? consensus_options_ : options_);
    const double own_residual = fit.plane.centroid.dot(fit.plane.normal);  // the origin's distance, signed
    result_.normals.row(i) = fit.plane.normal.transpose();
    residual_in_sigmas_[i] = std::abs(own_residual) / fit.sigma_noise;
    // A consensus pass only refines the normal: the confidence, noise scale, inlier flag
    // and projection describe the point's whole neighbourhood, as the first pass saw it.
    if (consensus_pass) return;
    result_.confidence[i] = fit.plane.planarity();
    result_.noise_scale[i] = fit.sigma_noise;
    result_.inlier[i] = std::abs(own_residual) <= options_.inlier_threshold * fit.sigma_noise;
    if (options_.denoise) {
      const Eigen::Vector3d query = ordered_.row(position).transpose();
      result_.denoised.row(i) = (query + projectOnLocalQuadric(workspace.local, fit, workspace.weights)).transpose();
    }
    neighbor_count_[i] = static_cast<int>(workspace.local.rows());
  }

  const NormalEstimationOptions& options_;
  NormalEstimationOptions consensus_options_;  // the options of a consensus pass
  const int n_;
  const std::vector<int> order_;
  const Points ordered_;
  const KdTree tree_;
  const int k_;
  NormalEstimationResult result_;
  std::vector<int> neighbor_count_;
  std::vector<char> fallback_;
  // Each point's distance to its own fitted plane in noise scales, from the last pass, and
  // from it the flags of the points a consensus pass keeps (empty in the first pass).
  std::vector<double> residual_in_sigmas_;
  std::vector<char> flagged_inliers_;
};

}  // namespace

NormalMethod parseNormalMethod(const std::string& name) {
  std::string lower = name;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lower == "pca") return NormalMethod::Pca;
  if (lower == "robust") return NormalMethod::Robust;
  if (lower == "lms") return NormalMethod::Lms;
  throw Error("unknown normal estimation method '" + name + "'; valid names: pca, robust, lms");
}

std::string normalMethodName(NormalMethod method) {
  switch (method) {
    case NormalMethod::Pca:
      return "pca";
    case NormalMethod::Robust:
      return "robust";
    case NormalMethod::Lms:
      return "lms";
  }
  return "unknown";
}

std::string NormalEstimationSummary::oneLine() const {
  char buffer[512];
  std::snprintf(buffer, sizeof buffer,
                "%s normals: %d points, %.1f neighbours (%d radius fallbacks), %.1f%% inliers, mean confidence %.3f, "
                "median noise scale %.3g m, %.2f s",
                normalMethodName(method).c_str(), num_points, mean_neighbors, num_radius_fallbacks,
                num_points > 0 ? 100.0 * num_inliers / num_points : 0.0, mean_confidence, median_noise_scale, seconds);
  return buffer;
}

NormalEstimationResult estimateNormals(const Points& points, const NormalEstimationOptions& options,
                                       const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  validate(points, options);
  NormalEstimator estimator(points, options);
  estimator.runPass("estimating normals", progress);
  if (options.method == NormalMethod::Robust) {
    for (int pass = 0; pass < options.consensus_passes; ++pass) {
      estimator.flagInliersOfLastPass();
      estimator.runPass("estimating normals without flagged outliers", progress);
    }
  }
  return estimator.finish(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

}  // namespace humanfit
