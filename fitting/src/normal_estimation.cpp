#include "humanfit/fitting/normal_estimation.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "humanfit/core/error.h"
#include "humanfit/core/kd_tree.h"
#include "humanfit/fitting/lms_plane_fit.h"
#include "humanfit/fitting/plane_fit.h"
#include "humanfit/fitting/spatial_order.h"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace humanfit {
namespace {

using LocalPoints = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

// Noise scales are floored at this fraction of sigma_loc, so that exact data (zero MAD)
// does not divide by zero.
constexpr double kNoiseFloor = 1e-6;
// Candidate sigma_loc factors of adaptive_scales.
constexpr double kAdaptiveFactors[] = {0.5, 0.7, 1.0};

struct PointFit {
  PlaneFit plane;
  double sigma_noise = 0.0;
  Eigen::VectorXd weights;  // #N final weights of the neighbours in the plane fit
};

// MLS denoising: the weighted least-squares quadric height field
// h(u, v) = a u^2 + b u v + c v^2 + d u + e v + f over the fitted plane (u, v along its
// eigenvectors), evaluated at the reference point's (u, v). A plane alone would sit at
// the neighbourhood's weighted centroid, inside a convex surface by about the sagitta.
// Returns the projection in local coordinates; the plane projection when the quadric is
// ill-posed (too few weighted points).
Eigen::Vector3d projectOnLocalQuadric(const LocalPoints& local, const PointFit& fit) {
  const Eigen::Vector3d& n = fit.plane.normal;
  const Eigen::Vector3d u_axis = n.unitOrthogonal();
  const Eigen::Vector3d v_axis = n.cross(u_axis);
  const Eigen::Vector3d plane_projection = n * fit.plane.centroid.dot(n);
  Eigen::Matrix<double, 6, 6> normal_matrix = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> right_side = Eigen::Matrix<double, 6, 1>::Zero();
  int weighted = 0;
  for (Eigen::Index j = 0; j < local.rows(); ++j) {
    if (!(fit.weights[j] > 0.0)) continue;
    ++weighted;
    const Eigen::Vector3d d = local.row(j).transpose() - fit.plane.centroid;
    const double u = d.dot(u_axis), v = d.dot(v_axis), h = d.dot(n);
    Eigen::Matrix<double, 6, 1> basis;
    basis << u * u, u * v, v * v, u, v, 1.0;
    normal_matrix.noalias() += fit.weights[j] * basis * basis.transpose();
    right_side.noalias() += fit.weights[j] * h * basis;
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
  if (options.k < 3) throw Error("normal estimation: k must be at least 3, got " + std::to_string(options.k));
  if (!(options.radius >= 0.0) || !std::isfinite(options.radius)) {
    throw Error("normal estimation: the radius must be finite and >= 0, got " + std::to_string(options.radius));
  }
  if (!(options.localization_scale >= 0.0) || !std::isfinite(options.localization_scale)) {
    throw Error("normal estimation: localization_scale must be finite and >= 0, got " +
                std::to_string(options.localization_scale));
  }
  if (!(options.noise_scale >= 0.0) || !std::isfinite(options.noise_scale)) {
    throw Error("normal estimation: noise_scale must be finite and >= 0, got " + std::to_string(options.noise_scale));
  }
  if (options.robust_iterations < 0) {
    throw Error("normal estimation: robust_iterations must be >= 0, got " + std::to_string(options.robust_iterations));
  }
  if (options.lms_samples < 1) {
    throw Error("normal estimation: lms_samples must be >= 1, got " + std::to_string(options.lms_samples));
  }
  if (!(options.inlier_threshold > 0.0)) {
    throw Error("normal estimation: inlier_threshold must be positive, got " + std::to_string(options.inlier_threshold));
  }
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

Eigen::VectorXd localizationWeights(const LocalPoints& local, const Eigen::Vector3d& reference, double sigma_loc) {
  const double scale = -0.5 / (sigma_loc * sigma_loc);
  return ((local.rowwise() - reference.transpose()).rowwise().squaredNorm() * scale).array().exp().matrix();
}

double noiseScale(const NormalEstimationOptions& options, const Eigen::VectorXd& residuals, double sigma_loc) {
  if (options.noise_scale > 0.0) return options.noise_scale;
  return std::max(medianAbsoluteDeviationScale(residuals), kNoiseFloor * sigma_loc);
}

Eigen::VectorXd planeResiduals(const LocalPoints& local, const PlaneFit& plane) {
  return (local.rowwise() - plane.centroid.transpose()) * plane.normal;
}

// PCA start, then robust_iterations IRLS steps (normal_estimation.h).
PointFit fitRobust(const LocalPoints& local, double sigma_loc, const NormalEstimationOptions& options) {
  const Eigen::VectorXd pca_weights = localizationWeights(local, Eigen::Vector3d::Zero(), sigma_loc);
  PointFit fit;
  fit.plane = fitWeightedPlane(local, pca_weights);
  fit.weights = pca_weights;
  Eigen::VectorXd residuals = planeResiduals(local, fit.plane);
  fit.sigma_noise = noiseScale(options, residuals, sigma_loc);
  if (options.method == NormalMethod::Pca) return fit;
  Eigen::VectorXd localization = pca_weights;
  Eigen::VectorXd weights(local.rows());
  for (int iteration = 0; iteration < options.robust_iterations; ++iteration) {
    if (options.recenter) {
      // The reference point moves to the projection of the input point (the origin).
      const Eigen::Vector3d reference = fit.plane.normal * fit.plane.centroid.dot(fit.plane.normal);
      localization = localizationWeights(local, reference, sigma_loc);
    }
    const RobustLoss loss = makeRobustLoss(options.loss, fit.sigma_noise);
    for (Eigen::Index j = 0; j < local.rows(); ++j) weights[j] = localization[j] * loss.weight(residuals[j]);
    if (!(weights.sum() > 0.0)) break;  // every point rejected (Tukey): keep the last plane
    fit.plane = fitWeightedPlane(local, weights);
    fit.weights = weights;
    residuals = planeResiduals(local, fit.plane);
    fit.sigma_noise = noiseScale(options, residuals, sigma_loc);
  }
  return fit;
}

PointFit fitAtScale(const LocalPoints& local, double sigma_loc, const NormalEstimationOptions& options,
                    std::mt19937& random) {
  if (options.method != NormalMethod::Lms) return fitRobust(local, sigma_loc, options);
  LmsPlaneOptions lms;
  lms.num_samples = options.lms_samples;
  lms.inlier_threshold = options.inlier_threshold;
  lms.noise_scale = options.noise_scale;
  lms.noise_floor = kNoiseFloor * sigma_loc;
  const LmsPlaneFit region = fitLmsPlane(local, localizationWeights(local, Eigen::Vector3d::Zero(), sigma_loc), lms, random);
  return {region.plane, region.sigma_noise, region.weights};
}

// The fit of one point: at the default scale, or the best of the adaptive candidates.
PointFit fitPoint(const LocalPoints& local, double default_sigma_loc, const NormalEstimationOptions& options,
                  std::mt19937& random) {
  if (!options.adaptive_scales) return fitAtScale(local, default_sigma_loc, options, random);
  PointFit best;
  double best_goodness = 0.0;
  bool first = true;
  for (double factor : kAdaptiveFactors) {
    const PointFit candidate = fitAtScale(local, factor * default_sigma_loc, options, random);
    const double goodness = candidate.plane.eigenvalues[0] / std::max(candidate.plane.eigenvalues[1], 1e-300);
    if (first || goodness < best_goodness) best = candidate, best_goodness = goodness, first = false;
  }
  return best;
}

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
    case NormalMethod::Pca: return "pca";
    case NormalMethod::Robust: return "robust";
    case NormalMethod::Lms: return "lms";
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
  const int n = static_cast<int>(points.rows());
  const KdTree tree(points);
  const std::vector<int> order = mortonOrder(points);

  NormalEstimationResult result;
  result.normals.resize(n, 3);
  result.confidence.resize(n);
  result.inlier.resize(n);
  result.noise_scale.resize(n);
  if (options.denoise) result.denoised.resize(n, 3);
  std::vector<int> neighbor_count(n);
  std::vector<char> fallback(n, 0);

#ifdef _OPENMP
  const int num_threads = options.num_threads > 0 ? options.num_threads : omp_get_max_threads();
#endif
  // Blocks of the spatial order, so the calling thread can report progress between them.
  const int block = std::max(4096, n / 100 + 1);
  for (int block_begin = 0; block_begin < n; block_begin += block) {
    const int block_end = std::min(n, block_begin + block);
#ifdef _OPENMP
#pragma omp parallel num_threads(num_threads)
#endif
    {
      std::vector<int> indices;
      std::vector<double> squared_distances;
      LocalPoints local;
#ifdef _OPENMP
#pragma omp for schedule(dynamic, 64)
#endif
      for (int position = block_begin; position < block_end; ++position) {
        const int i = order[position];
        const Eigen::Vector3d query = points.row(i).transpose();
        double sigma_loc = options.localization_scale;
        if (options.radius > 0.0) {
          tree.radiusSearch(query, options.radius, indices, squared_distances);
          if (indices.size() < 3) {
            tree.kNearest(query, options.k, indices, squared_distances);
            fallback[i] = 1;
          }
        } else {
          tree.kNearest(query, options.k, indices, squared_distances);
        }
        if (sigma_loc == 0.0) {
          sigma_loc = options.radius > 0.0 && !fallback[i] ? options.radius : std::sqrt(squared_distances.back());
          if (!(sigma_loc > 0.0)) sigma_loc = 1.0;  // all neighbours coincide: any scale gives the same weights
        }
        const int count = static_cast<int>(indices.size());
        local.resize(count, 3);
        for (int j = 0; j < count; ++j) local.row(j) = points.row(indices[j]) - query.transpose();
        // The sampler's seed depends on the point only, so results do not depend on threads.
        std::mt19937 random(options.seed * 2654435761u + static_cast<unsigned>(i));
        const PointFit fit = fitPoint(local, sigma_loc, options, random);
        const double own_residual = fit.plane.centroid.dot(fit.plane.normal);  // the origin's distance, signed
        result.normals.row(i) = fit.plane.normal.transpose();
        result.confidence[i] = fit.plane.planarity();
        result.noise_scale[i] = fit.sigma_noise;
        result.inlier[i] = std::abs(own_residual) <= options.inlier_threshold * fit.sigma_noise;
        if (options.denoise) result.denoised.row(i) = (query + projectOnLocalQuadric(local, fit)).transpose();
        neighbor_count[i] = count;
      }
    }
    if (progress) progress("estimating normals", static_cast<double>(block_end) / n);
  }

  NormalEstimationSummary& summary = result.summary;
  summary.num_points = n;
  summary.method = options.method;
  double total_neighbors = 0.0;
  for (int i = 0; i < n; ++i) total_neighbors += neighbor_count[i];
  summary.mean_neighbors = total_neighbors / n;
  summary.num_radius_fallbacks = static_cast<int>(std::count(fallback.begin(), fallback.end(), 1));
  summary.num_inliers = static_cast<int>(result.inlier.count());
  summary.mean_confidence = result.confidence.mean();
  std::vector<double> scales(result.noise_scale.data(), result.noise_scale.data() + n);
  std::nth_element(scales.begin(), scales.begin() + n / 2, scales.end());
  summary.median_noise_scale = scales[n / 2];
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace humanfit
