#pragma once
// Plane fit of one neighbourhood that keeps to one side of a sharp feature: least median
// of squares (LMS) from random minimal samples, then a forward search that grows the
// inlier set (Fleishman, Cohen-Or and Silva 2005, "Robust moving least-squares fitting with
// sharp features", section 4). Regions are found one after the other on the points not
// yet claimed; the reference point (the origin of the local coordinates) takes the plane
// of the region it lies closest to, so a point near a crease gets the normal of its own
// side, not the average of both. The forward search grows in batches (every point within
// the threshold of the current fit joins, then the region is refitted) rather than one
// point at a time as in the paper; regions smaller than max(4, #N/8) are not kept, and a
// neighbourhood without any region falls back to the weighted PCA plane.

#include <Eigen/Core>
#include <random>

#include "humanfit/fitting/plane_fit.h"

namespace humanfit {

struct LmsPlaneOptions {
  // Random 3-point samples per region.
  int num_samples = 50;
  // Forward search: a point joins the region while its distance to the region's plane is
  // at most inlier_threshold * sigma_noise.
  double inlier_threshold = 2.5;
  // sigma_noise in the local units; 0 estimates it per region: first the 30% quantile of
  // the distances to the LMS plane over 0.3853 (the LMS median scale of Rousseeuw and Leroy
  // 1987 is about twice the noise near a crease, where a side holds only half of the
  // points), then, after each refit of the forward search, the region's own RMS distance
  // corrected for the truncation at inlier_threshold (Rousseeuw and Leroy 1987, 5.1).
  double noise_scale = 0.0;
  // Lower bound of the estimated sigma_noise (exact data).
  double noise_floor = 1e-12;
  // Regions looked for at most (two sides of a crease, three at a corner).
  int max_regions = 3;
};

// Checks num_samples and max_regions >= 1, inlier_threshold finite and > 0, noise_scale
// and noise_floor finite and >= 0; throws humanfit::Error naming the field. fitLmsPlane
// calls it.
void validateLmsPlaneOptions(const LmsPlaneOptions& options);

struct LmsPlaneFit {
  PlaneFit plane;            // the weighted PCA plane of the chosen region
  double sigma_noise = 0.0;  // that region's noise scale
  Eigen::VectorXd weights;   // #N weights of the final fit (localisation weight in the region, else 0)
  int region_size = 0;       // points in the chosen region
  int num_regions = 0;       // regions found
};

// Inputs:
//   local    #N by 3 neighbour positions relative to the reference point, #N >= 3
//   weights  #N localisation weights (> 0) used in the regions' final PCA fits
//   options  see LmsPlaneOptions
//   random   the sampler (one per thread)
LmsPlaneFit fitLmsPlane(const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>& local,
                        const Eigen::Ref<const Eigen::VectorXd>& weights, const LmsPlaneOptions& options,
                        std::mt19937& random);

}  // namespace humanfit
