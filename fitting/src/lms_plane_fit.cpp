#include "humanfit/fitting/lms_plane_fit.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "humanfit/fitting/robust_loss.h"

namespace humanfit {
namespace {

using LocalPoints = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct Region {
  PlaneFit plane;
  double sigma = 0.0;
  std::vector<int> members;
};

double distanceToPlane(const Eigen::Ref<const LocalPoints>& local, int j, const Eigen::Vector3d& point,
                       const Eigen::Vector3d& normal) {
  return std::abs((local.row(j).transpose() - point).dot(normal));
}

// The plane through 3 random points of `candidates` with the least median squared
// distance of the candidates (Rousseeuw 1984), and that median; false if every sample
// was degenerate.
bool leastMedianPlane(const Eigen::Ref<const LocalPoints>& local, const std::vector<int>& candidates, int num_samples,
                      std::mt19937& random, Eigen::Vector3d& best_point, Eigen::Vector3d& best_normal,
                      double& best_median) {
  const int m = static_cast<int>(candidates.size());
  std::uniform_int_distribution<int> pick(0, m - 1);
  std::vector<double> squared(m);
  const std::size_t half = static_cast<std::size_t>((m + 3) / 2);  // h = (n + p + 1) / 2, p = 3
  bool found = false;
  for (int sample = 0; sample < num_samples; ++sample) {
    const int a = pick(random), b = pick(random), c = pick(random);
    if (a == b || b == c || a == c) continue;
    const Eigen::Vector3d pa = local.row(candidates[a]).transpose();
    Eigen::Vector3d normal =
        (local.row(candidates[b]).transpose() - pa).cross(local.row(candidates[c]).transpose() - pa);
    if (!(normal.norm() > 1e-300)) continue;
    normal.normalize();
    for (int j = 0; j < m; ++j) squared[j] = std::pow(distanceToPlane(local, candidates[j], pa, normal), 2);
    std::nth_element(squared.begin(), squared.begin() + (half - 1), squared.end());
    const double median = squared[half - 1];
    if (!found || median < best_median) {
      best_point = pa, best_normal = normal, best_median = median, found = true;
    }
  }
  return found;
}

// The starting noise scale of a region from the distances of the candidates to its LMS
// plane: the 30% quantile of |r| over Phi^-1(0.65) = 0.3853, consistent for Gaussian noise
// while the region holds at least 30% of the candidates (a face at a cube corner holds a
// third). The LMS scale (the median) is inflated when the region holds about half.
double lowQuantileScale(const Eigen::Ref<const LocalPoints>& local, const std::vector<int>& candidates,
                        const Eigen::Vector3d& point, const Eigen::Vector3d& normal) {
  std::vector<double> distances(candidates.size());
  for (std::size_t c = 0; c < candidates.size(); ++c)
    distances[c] = distanceToPlane(local, candidates[c], point, normal);
  const std::size_t index = static_cast<std::size_t>(0.3 * (distances.size() - 1));
  std::nth_element(distances.begin(), distances.begin() + index, distances.end());
  return distances[index] / 0.3853;
}

// E[Z^2 | |Z| <= t] for a standard normal Z: 1 - 2 t phi(t) / (2 Phi(t) - 1).
double truncatedVarianceFactor(double t) {
  const double density = std::exp(-0.5 * t * t) / std::sqrt(2.0 * M_PI);
  return std::max(1e-3, 1.0 - 2.0 * t * density / std::erf(t / std::sqrt(2.0)));
}

// 1.4826 MAD of the distances to a plane.
double medianAbsoluteDeviationScaleOfPlane(const Eigen::Ref<const LocalPoints>& local, const PlaneFit& plane) {
  return medianAbsoluteDeviationScale((local.rowwise() - plane.centroid.transpose()) * plane.normal);
}

PlaneFit fitMembers(const Eigen::Ref<const LocalPoints>& local, const Eigen::Ref<const Eigen::VectorXd>& weights,
                    const std::vector<int>& members) {
  LocalPoints subset(members.size(), 3);
  Eigen::VectorXd subset_weights(members.size());
  for (std::size_t m = 0; m < members.size(); ++m) {
    subset.row(m) = local.row(members[m]);
    subset_weights[m] = weights[members[m]];
  }
  return fitWeightedPlane(subset, subset_weights);
}

}  // namespace

LmsPlaneFit fitLmsPlane(const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>& local,
                        const Eigen::Ref<const Eigen::VectorXd>& weights, const LmsPlaneOptions& options,
                        std::mt19937& random) {
  validateLmsPlaneOptions(options);
  const int n = static_cast<int>(local.rows());
  const int minimum_region = std::max(4, n / 8);
  std::vector<int> remaining(n);
  std::iota(remaining.begin(), remaining.end(), 0);
  std::vector<Region> regions;
  while (static_cast<int>(regions.size()) < options.max_regions &&
         static_cast<int>(remaining.size()) >= minimum_region) {
    Eigen::Vector3d point = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::UnitZ();
    double median = 0.0;
    if (!leastMedianPlane(local, remaining, options.num_samples, random, point, normal, median)) break;
    Region region;
    region.sigma = options.noise_scale > 0.0
                       ? options.noise_scale
                       : std::max(options.noise_floor, lowQuantileScale(local, remaining, point, normal));
    // Forward search, grown in batches: every remaining point within the threshold of the
    // current fit joins, the region is refitted, until the membership no longer changes.
    // The LMS scale is the median residual of the whole neighbourhood, inflated (about 2x
    // at 0.5% noise on the cube) when the region holds little more than half of it; so
    // after each refit the scale is re-estimated from the region's own residuals (the
    // reweighted least-squares scale of Rousseeuw and Leroy 1987, section 5.1, corrected for
    // the truncation at inlier_threshold sigma), which keeps a plane from growing across a crease.
    for (int step = 0; step < 10; ++step) {
      const double threshold = options.inlier_threshold * region.sigma;
      std::vector<int> members;
      for (int j : remaining) {
        if (distanceToPlane(local, j, point, normal) <= threshold) members.push_back(j);
      }
      if (members == region.members || members.size() < 3) break;
      region.members = members;
      region.plane = fitMembers(local, weights, members);
      point = region.plane.centroid;
      normal = region.plane.normal;
      if (options.noise_scale == 0.0 && members.size() > 3) {
        double squares = 0.0;
        for (int j : members) squares += std::pow(distanceToPlane(local, j, point, normal), 2);
        region.sigma =
            std::max(options.noise_floor, std::sqrt(squares / (static_cast<double>(members.size() - 3) *
                                                               truncatedVarianceFactor(options.inlier_threshold))));
      }
    }
    if (static_cast<int>(region.members.size()) < minimum_region) break;
    std::vector<int> rest;
    std::set_difference(remaining.begin(), remaining.end(), region.members.begin(), region.members.end(),
                        std::back_inserter(rest));
    remaining = rest;
    regions.push_back(region);
  }

  LmsPlaneFit result;
  result.num_regions = static_cast<int>(regions.size());
  result.weights = Eigen::VectorXd::Zero(n);
  if (regions.empty()) {  // no consistent region (isotropic blob): plain weighted PCA
    result.plane = fitWeightedPlane(local, weights);
    result.sigma_noise = std::max(options.noise_floor, medianAbsoluteDeviationScaleOfPlane(local, result.plane));
    result.weights = weights;
    result.region_size = n;
    return result;
  }
  // The reference point (the origin) takes the region whose plane passes closest to it.
  const Region* chosen = &regions.front();
  for (const Region& region : regions) {
    if (std::abs(region.plane.centroid.dot(region.plane.normal)) <
        std::abs(chosen->plane.centroid.dot(chosen->plane.normal))) {
      chosen = &region;
    }
  }
  result.plane = chosen->plane;
  result.sigma_noise = chosen->sigma;
  result.region_size = static_cast<int>(chosen->members.size());
  for (int j : chosen->members) result.weights[j] = weights[j];
  return result;
}

}  // namespace humanfit
