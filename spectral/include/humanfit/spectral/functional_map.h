#pragma once
// Functional map estimation (Ovsjanikov et al. 2012, "Functional Maps"; the energy of
// Nogneng and Ovsjanikov 2017 for the descriptor-commutativity term).
//
// Convention used throughout spectral/: a point-to-point map pi sends each SOURCE vertex to
// a TARGET vertex; its functional map is the pull-back of target functions onto the
// source, C = Phi_s^T M_s Pi Phi_t (k_s by k_t), mapping target coefficients to source
// coefficients. So C b_t ~= a_s for corresponding functions f_s = f_t o pi.
//
// Energy (C is k_s by k_t; A = Phi_s^T M_s F, B = Phi_t^T M_t G for corresponding
// descriptor columns F on the source and G on the target, each column scaled to unit M-norm):
//   descriptor_weight            * ||C B - A||^2
// + laplacian_commutativity_weight * ||C Lambda_t - Lambda_s C||^2   (eigenvalues times area,
//                                  squared differences scaled to unit Frobenius norm)
// + descriptor_commutativity_weight * sum_d ||C D_t^d - D_s^d C||^2,  D^d = Phi^T M diag(f_d) Phi
// + orientation_weight * sum_d ||C O_t^d - O_s^d C||^2   (orientation_operator.h; each pair
//                                  scaled to a mean Frobenius norm of 1)
// a quadratic in C solved exactly: per row when the last two weights are 0 (the rows
// decouple), else as one dense (k_s k_t)-unknown system (k_s k_t <= 6400). With `orthogonal`, the
// minimiser is projected to the nearest (semi-)orthogonal matrix U V^T of its SVD (an
// isometry's functional map is orthogonal).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "humanfit/spectral/eigenpairs.h"

namespace humanfit {

struct FunctionalMapOptions {
  double descriptor_weight = 1.0;
  double laplacian_commutativity_weight = 1e-2;
  double descriptor_commutativity_weight = 1e-1;
  // Needs the operators (estimateFunctionalMap's `orientation`); 0 leaves the term out.
  double orientation_weight = 0;
  bool orthogonal = false;
};

// The orientation term's operators, one pair per descriptor column (orientationOperators of
// orientation_operator.h on each shape's basis and descriptors).
struct OrientationOperatorPairs {
  std::vector<Eigen::MatrixXd> source;  // k_s by k_s each
  std::vector<Eigen::MatrixXd> target;  // k_t by k_t each
};

// Checks that the four weights are finite and >= 0; throws humanfit::Error naming the
// field. estimateFunctionalMap calls it.
void validateFunctionalMapOptions(const FunctionalMapOptions& options);

struct FunctionalMapSummary {
  double descriptor_residual = 0;  // ||C B - A||_F / ||A||_F at the solution
  double energy = 0;               // the whole energy at the minimiser (before `orthogonal`)
  int num_descriptors = 0;
  std::string oneLine() const;
};

// Inputs:
//   source, target                 eigenbases (#V_s by k_s, #V_t by k_t)
//   source_mass, target_mass       mass matrices
//   source_area, target_area       surface areas (for the eigenvalue scaling)
//   source_descriptors             #V_s by d; target_descriptors #V_t by d, column j of
//                                  one corresponding to column j of the other
//   orientation                    needed when options.orientation_weight > 0: one pair
//                                  per descriptor column
// Returns C, k_s by k_t. Throws humanfit::Error on mismatched sizes, missing orientation
// operators or too large a system.
Eigen::MatrixXd estimateFunctionalMap(const Eigenbasis& source, const SparseMatrix& source_mass, double source_area,
                                      const Eigen::MatrixXd& source_descriptors, const Eigenbasis& target,
                                      const SparseMatrix& target_mass, double target_area,
                                      const Eigen::MatrixXd& target_descriptors,
                                      const FunctionalMapOptions& options = {}, FunctionalMapSummary* summary = nullptr,
                                      const OrientationOperatorPairs* orientation = nullptr);

}  // namespace humanfit
