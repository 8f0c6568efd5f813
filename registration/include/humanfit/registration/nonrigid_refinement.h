#pragma once
// Non-rigid refinement (issue 6, step 5): the fitted model mesh deformed onto the scan by
// free per-vertex positions x_i (offsets d_i = x_i - p_i from the start positions p_i).
//
// Energy (each sum is divided by its number of terms: #V, #P, half-edges, #V, edges, with
// dropped data pairs counting as zero, so the weights do not depend on the mesh or scan
// resolution; reported costs are this E, without the proximal term of NonrigidOptions):
//   E(x) = w_m2s  mean_i    rho_m2s( n_q(i) . (x_i - q(i)) )                 model to scan
//        + w_s2m  mean_s    rho_s2m( n_f(s) . (sum_k b_sk x_{f_k(s)} - s) )  scan to model
//        + w_arap mean_(i,j) || (x_i - x_j) - R_i (p_i - p_j) ||^2           ARAP
//        + w_lap  mean_i    || d_i - mean_{j in N(i)} d_j ||^2               Laplacian of d
//        + w_edge mean_(i,j) ( |x_i - x_j| - |p_i - p_j| )^2                 edge lengths
// with
//   q(i), n_q(i)  the scan point nearest to model vertex i and its (unit) normal (for a scan
//                 mesh: the closest point of its surface and that face's normal);
//   f(s), b_s     the face of the current mesh closest to scan point s and the barycentric
//                 coordinates of that closest point; n_f(s) the face's unit normal;
//   R_i           per-vertex rotations (Sorkine and Alexa 2007, "As-rigid-as-possible
//                 surface modeling", eq. 3, uniform weights), the start mesh being the
//                 rest shape; the ARAP sum runs over both half-edges (i,j) of each edge;
//   N(i)          the one-ring of i (uniform "umbrella" Laplacian of the displacement
//                 field, which keeps the displacements smooth rather than the shape);
//   rho           a loss of fitting/robust_loss.h's zoo in the Ceres form rho(r^2).
// A pair is dropped when its normals (the model vertex normal resp. the face normal and the
// scan normal) differ by more than normal_threshold_degrees (normal-compatible chamfer).
//
// Minimisation (an ICP-style outer loop of `rounds` correspondence updates):
//   each round  correspondences are found for the current mesh (k-d tree of the scan or
//               MeshClosestPoint of a scan mesh; MeshClosestPoint of the model mesh), the
//               robust losses are turned into fixed IRLS weights rho'(r^2) at the current
//               residuals, and the sparse #V by #V system (shared by x, y and z; the
//               point-to-plane terms enter through plane projections, see the .cpp)
//               of the now quadratic energy (data, ARAP and edge Laplacians,
//               umbrella operator U^T U, a small proximal term) is Cholesky-factored once;
//   each iteration  (alternating local/global, Sorkine and Alexa 2007 section 3; for the
//               edge term as in Liu et al. 2013, "Fast simulation of mass-spring
//               systems") the local step fits R_i (SVD of the covariance, reflections
//               removed) and the target edge vectors l_e (x_i - x_j)/|x_i - x_j|, the
//               global step solves the factored system for x (one back-substitution).
// The regulariser weights follow a stiff-to-soft schedule: round r (0-based) of R uses
// weight * stiffness_start^(1 - r/(R-1)) (geometric from stiffness_start times the weight
// down to the weight itself in the last round).
#include <string>
#include <vector>

#include "humanfit/core/mesh.h"
#include "humanfit/core/progress.h"
#include "humanfit/fitting/robust_loss.h"

namespace humanfit {

// One direction of the chamfer data term.
struct NonrigidDataTerm {
  double weight = 1.0;  // >= 0; 0 switches the direction off
  LossType loss = LossType::Cauchy;
  double sigma = 0.005;  // metres, > 0: the loss scale is tuningConstant(loss) * sigma
};

struct NonrigidOptions {
  int rounds = 8;                          // correspondence updates, >= 1
  int iterations_per_round = 4;            // local/global iterations per round, >= 1
  NonrigidDataTerm scan_to_model;          // scan point to the closest point of the mesh, face normal
  NonrigidDataTerm model_to_scan;          // model vertex to the nearest scan point, scan normal
  double normal_threshold_degrees = 60.0;  // in (0, 180]; pairs whose normals differ more are dropped
  // Partial scans: model vertices farther than this (metres) from their scan point get no
  // model-to-scan pair, so only the vertices the scan saw are pulled to it. 0: no limit.
  double max_model_to_scan_distance = 0.0;
  // Weight (>= 0, in units of the data weights) of a term mean_i ||x_i - p_i||^2 over the
  // vertices in no data pair of the round, holding what the scan did not see where the
  // start (the model fit) put it rather than letting it drift with the seen side; not part
  // of the reported costs.
  double unpaired_anchor_weight = 0.0;
  // Regulariser weights (>= 0), relative to the data weights. The defaults were chosen on
  // simulated scans (2 mm noise) of a body whose start differs in shape (bench_nonrigid.cpp,
  // nonrigid_refinement_test.cpp); softer values follow finer scan detail and more noise.
  double arap_weight = 30.0;
  double laplacian_weight = 30.0;
  double edge_weight = 1.0;
  double stiffness_start = 16.0;  // >= 1: regulariser multiplier in round 0 (1 = no schedule)
  // Weight (>= 0, in units of the data weights) of a proximal term mean_i ||x_i - x_i^round||^2
  // pulling each vertex towards its position at the start of the round. It keeps the
  // system positive definite when the data do not constrain every direction and damps
  // the first rounds; it vanishes at convergence. Must be > 0 if every other term is 0.
  double proximal_weight = 1e-3;
  // >= 1: threads of the local steps (rotations, edge directions). The closest-point and
  // nearest-neighbour queries run on core's parallelFor (all hardware threads).
  int num_threads = 2;
};

// What one round did.
struct NonrigidRoundReport {
  double cost = 0.0;              // E(x) at the end of the round (its correspondences)
  double data_cost = 0.0;         // the two data terms of cost
  double regularizer_cost = 0.0;  // ARAP + Laplacian + edge terms (scheduled weights)
  double mean_scan_to_model_distance =
      0.0;                      // metres: mean distance of the scan points to the mesh at the round's start
  int scan_to_model_pairs = 0;  // pairs kept after the normal test
  int model_to_scan_pairs = 0;
  double regularizer_scale = 1.0;       // the schedule's multiplier of the regulariser weights
  double seconds = 0.0;                 // wall-clock seconds of the round, of which
  double correspondence_seconds = 0.0;  //   closest points, nearest neighbours, IRLS weights
  double factorization_seconds = 0.0;   //   assembling and factoring the system matrix
  double iteration_seconds = 0.0;       //   the local/global iterations
};

struct NonrigidResult {
  TriangleMesh mesh;  // the refined mesh: the start's faces, moved vertices, vertex normals
  std::vector<NonrigidRoundReport> rounds;
  double final_mean_scan_to_model_distance = 0.0;  // metres, scan points to the refined mesh
  double seconds = 0.0;                            // wall-clock seconds of the whole refinement
  // One line per round and a total, for logs.
  std::string summary() const;
};

// Throws humanfit::Error naming the first invalid option, its value and the valid range.
void validateNonrigidOptions(const NonrigidOptions& options);

// Deforms `start` onto `scan` (see the header comment).
// Inputs:
//   start     the fitted model mesh (model topology): #V >= 3 finite vertices, #F >= 1 faces
//             with indices in range; its normals are ignored (recomputed)
//   scan      #P >= 1 finite points with #P unit normals pointing out of the body (required:
//             estimate and orient them first, fitting/normal_estimation.h); colours and
//             scalars are ignored
//   options   see NonrigidOptions
//   progress  called with stage "non-rigid refinement" and fraction 0 before the first
//             round, then (r + 1) / rounds after round r
// Model-to-scan pairs go to the nearest scan point and its normal.
// Returns the refined mesh and per-round reports.
// Throws humanfit::Error on invalid options, an empty or non-finite mesh or scan, missing
// or wrongly sized or non-finite or zero scan normals, or face indices out of range.
NonrigidResult refineNonrigid(const TriangleMesh& start, const PointCloud& scan, const NonrigidOptions& options = {},
                              const ProgressCallback& progress = {});

// The same against a scan mesh (any connectivity, #F >= 1): model-to-scan pairs go to the
// closest point of the scan's surface and take that face's normal (better than the nearest
// vertex when the scan is coarser than the model). Scan-to-model pairs start at the scan's
// vertices. Normals: the mesh's vertex normals when given (pointing out of the body; each
// face normal is then turned to agree with its corners'), else area-weighted normals of the
// faces, so the faces must then wind counter-clockwise seen from outside.
// Throws as above, and on a scan face index out of range or (without normals) a vertex in
// no face of non-zero area.
NonrigidResult refineNonrigid(const TriangleMesh& start, const TriangleMesh& scan_mesh,
                              const NonrigidOptions& options = {}, const ProgressCallback& progress = {});

}  // namespace humanfit
