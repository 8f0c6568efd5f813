#pragma once
// Normal estimation for scanned point clouds: weighted PCA (the baseline), robust IRLS
// plane fits with any loss of the zoo, and least-median-of-squares with a forward search
// for points near sharp features (Fleishman, Cohen-Or and Silva 2005, "Robust moving
// least-squares fitting with sharp features"). Normals come out unoriented (arbitrary
// sign); orient them with normal_orientation.h.
//
// For each point p_i, with neighbours q_j (k nearest, or within a radius) in coordinates
// centred on p_i (double precision, so far-from-origin scans lose nothing):
//   localisation weight  w_j = exp(-|q_j - p|^2 / (2 sigma_loc^2)), p the reference point
//   PCA      plane of the w-weighted scatter (plane_fit.h)
//   robust   IRLS from the PCA plane: w_j * weight(r_j), r_j the distance of q_j to the
//            current plane, loss scale tuningConstant(loss) * sigma_noise; optionally the
//            reference point p moves to its projection on the plane (the MLS fixed point)
//   lms      see lms_plane_fit.h
// Multithreaded over points (parallelFor, chunks claimed dynamically). The
// k-d tree is built once over a copy of the points in spatial (Morton) order and queried in
// that order, so consecutive queries touch nearby memory; each thread reuses preallocated
// buffers (no heap allocation per point). Measured on 1M points, k = 16 (bench_normals):
// PCA about 2.5-2.9 CPU-seconds, Open3D 0.16 estimate_normals 2.8-3.3 on the same machine.

#include <Eigen/Core>
#include <string>

#include "humanfit/core/mesh.h"
#include "humanfit/core/progress.h"
#include "humanfit/fitting/robust_loss.h"

namespace humanfit {

enum class NormalMethod {
  Pca,     // weighted PCA plane fit: fastest; biased by outliers and across creases
  Robust,  // IRLS with a robust loss, warm-started from PCA: near-surface outliers
  Lms,     // LMS + forward search: sharp features (creases, edges) and outliers; slowest
};

// "pca", "robust" or "lms" (case-insensitive). Throws humanfit::Error listing the valid names.
NormalMethod parseNormalMethod(const std::string& name);
std::string normalMethodName(NormalMethod method);

struct NormalEstimationOptions {
  NormalMethod method = NormalMethod::Robust;
  // Neighbourhood: the k nearest points (the point itself included) when radius is 0,
  // otherwise every point closer than radius (metres). k must be >= 3. A radius
  // neighbourhood with fewer than 3 points falls back to the k nearest.
  int k = 20;
  double radius = 0.0;
  // sigma_loc in metres; 0 (the default) derives it from the local point spacing: the
  // distance to the farthest neighbour of the k nearest, or the radius.
  double localization_scale = 0.0;
  // Robust method: the loss and the noise scale sigma_noise in metres; 0 (the default)
  // re-estimates sigma_noise per point and iteration as 1.4826 MAD of the neighbourhood's
  // residuals.
  LossType loss = LossType::Cauchy;
  double noise_scale = 0.0;
  // Reweighting steps after the PCA start (3 to 5 suffice: each costs one weighted PCA).
  int robust_iterations = 4;
  // Robust method: move the reference point to its projection on the fitted plane at each
  // iteration (the MLS fixed point) instead of keeping it at the input point.
  bool recenter = false;
  // Robust method: consensus passes. Each refits every point (one IRLS step from the PCA
  // start) without the neighbours whose distance to their own plane of the previous pass
  // exceeded consensus_threshold * sigma_noise (all are kept when fewer than 3 would
  // remain). A near-surface outlier that one neighbourhood's reweighting cannot tell from
  // noise is judged by its own neighbourhood as well. 0 passes: plain IRLS. Measured
  // (20% near-surface + 10% scattered outliers, 0.5% noise, k = 30, ratio to PCA): plain
  // 0.61 sphere / 0.65 cylinder, 2 passes at 1.5 sigma 0.46 / 0.49 (PCA of the clean points
  // alone: 0.44 / 0.45); each pass costs about 0.6 times a PCA estimate. The passes only
  // refine the normals: confidence, noise_scale, inlier and denoised come from the first.
  // Off by default: on clean data with small neighbourhoods the trimming costs accuracy (a
  // clean sphere at 0.1% noise, k = 16: 1.4% of the normals beyond 3 degrees, none without).
  // Use 2 for scans with many near-surface outliers.
  int consensus_passes = 0;
  double consensus_threshold = 1.5;
  // Pick sigma_loc per point among {0.5, 0.7, 1} x the default by the best local goodness
  // of fit (smallest lambda0 / lambda1 of the final fit: noise favours large, curvature
  // small neighbourhoods). Costs three fits per point.
  bool adaptive_scales = false;
  // Lms method: random minimal samples (3 points) per region, and the seed of the sampler
  // (results do not depend on the number of threads).
  int lms_samples = 50;
  unsigned seed = 1;
  // A point is an inlier when its distance to its own fitted plane is at most
  // inlier_threshold * sigma_noise (also the forward search's acceptance threshold).
  double inlier_threshold = 2.5;
  // Also return the points projected onto a weighted quadric height field over their
  // fitted planes (MLS denoising; the fit's weights, so outliers do not pull).
  bool denoise = false;
  // Threads; 0 uses all cores.
  int num_threads = 0;
};

// Checks k >= 3, radius, localization_scale and noise_scale finite and >= 0,
// robust_iterations and consensus_passes >= 0, consensus_threshold and inlier_threshold
// finite and > 0, lms_samples >= 1 and num_threads >= 0; throws humanfit::Error naming the
// field. estimateNormals calls it.
void validateNormalEstimationOptions(const NormalEstimationOptions& options);

struct NormalEstimationSummary {
  int num_points = 0;
  NormalMethod method = NormalMethod::Robust;
  double mean_neighbors = 0.0;   // mean neighbourhood size
  int num_radius_fallbacks = 0;  // radius neighbourhoods too small, replaced by the k nearest
  int num_inliers = 0;
  double mean_confidence = 0.0;
  double median_noise_scale = 0.0;  // median over points of sigma_noise (metres)
  double seconds = 0.0;
  // "robust normals: 12000 points, 20.0 neighbours, 96.1% inliers, confidence 0.93, ..."
  std::string oneLine() const;
};

struct NormalEstimationResult {
  Points normals;                                // #P by 3 unit normals, unoriented
  Eigen::VectorXd confidence;                    // #P planarity of the final fit, 0..1 (PlaneFit::planarity)
  Eigen::Array<bool, Eigen::Dynamic, 1> inlier;  // #P see inlier_threshold
  Eigen::VectorXd noise_scale;                   // #P sigma_noise used per point (metres)
  Points denoised;                               // #P by 3 MLS projections when options.denoise, else empty
  NormalEstimationSummary summary;
};

// Estimates a normal per point.
// Inputs:
//   points    #P by 3 positions, all finite, #P >= k (k-nearest) or >= 3 (radius)
//   options   see NormalEstimationOptions
//   progress  optional; called from the calling thread with stage "estimating normals"
// Throws humanfit::Error on an empty cloud, a non-finite point (its index named), fewer
// points than k, or invalid options (k < 3, negative radius or scales, iterations < 0).
NormalEstimationResult estimateNormals(const Points& points, const NormalEstimationOptions& options = {},
                                       const ProgressCallback& progress = {});

}  // namespace humanfit
