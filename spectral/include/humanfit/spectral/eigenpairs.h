#pragma once
// The k smallest eigenpairs of the generalised problem L phi = lambda M phi (L the
// positive semi-definite Laplacian, M the mass matrix), by Spectra's Lanczos solver in
// shift-invert mode. The operator (L - sigma M)^-1 uses a sparse LDL^T (SimplicialLDLT)
// factorisation. The first run's sigma is slightly below zero, so that L - sigma M is
// positive definite even though L has a zero eigenvalue per connected component; for
// larger k further runs take later slices of the spectrum at shifts inside it
// (EigenpairOptions::slice_size), where L - sigma M is indefinite and the signs of D
// count the eigenvalues below sigma. (Spectra's stock SymShiftInvert uses SparseLU,
// markedly slower.)

#include <Eigen/Core>
#include <string>

#include "humanfit/spectral/cotangent_laplacian.h"

namespace humanfit {

struct EigenpairOptions {
  // Number of eigenpairs wanted (1..#V-1). Up to a few hundred is routine.
  int count = 100;
  // Shift sigma = -relative_shift * (mean of L_ii / M_ii). Small enough not to disturb
  // the solver's conditioning, large enough to keep L - sigma M definite.
  double relative_shift = 1e-5;
  // Spectrum slicing: more than 1.25 slice_size pairs are computed by consecutive
  // shift-invert runs of about slice_size pairs each, every run at its own shift, with the
  // spectrum index of each pair taken from the inertia of that shift's factorisation.
  // Faster from about a hundred pairs on (the Lanczos basis, and its #V x subspace^2
  // reorthogonalisation, stay small; docs/performance.md).
  // 0: always one run.
  int slice_size = 50;
  // Lanczos subspace size of each run; 0 chooses max(2 k + 1, k + 32) for a run of k
  // pairs, capped at #V.
  int subspace_size = 0;
  // Restart limit and relative tolerance of Spectra's compute().
  int max_iterations = 1000;
  double tolerance = 1e-12;
};

// Checks count >= 1, relative_shift and tolerance finite and > 0, slice_size and
// subspace_size >= 0, max_iterations >= 1; throws humanfit::Error naming the field.
// laplacianEigenpairs calls it (and checks count against the shape's size itself).
void validateEigenpairOptions(const EigenpairOptions& options);

struct EigenpairSummary {
  int count = 0;
  int iterations = 0;                   // Lanczos restarts
  int operator_applications = 0;        // solves with the factorisations
  int slices = 0;                       // shift-invert runs (see EigenpairOptions::slice_size)
  double shift = 0;                     // sigma of the first run
  double max_orthonormality_error = 0;  // max |Phi^T M Phi - I|
  double max_relative_residual = 0;     // max_i |L phi_i - lambda_i M phi_i|_2 / (|L|_1 |phi_i|_2)
  double seconds = 0;
  std::string oneLine() const;
};

struct Eigenbasis {
  Eigen::VectorXd eigenvalues;   // k, ascending
  Eigen::MatrixXd eigenvectors;  // #V by k, M-orthonormal; each column's entry of largest
                                 // magnitude (first such index) is positive (deterministic sign)
  EigenpairSummary summary;
  int size() const { return static_cast<int>(eigenvalues.size()); }
};

// Inputs:
//   laplacian  #V by #V symmetric positive semi-definite (cotangentLaplacian)
//   mass       #V by #V symmetric positive definite (massMatrix), diagonal or full
//   options    see EigenpairOptions
// Returns the k smallest eigenpairs.
// Throws humanfit::Error when the sizes disagree, count is out of range, a vertex has no
// mass (unreferenced or only in degenerate faces: its index is named), the factorisation
// fails, or Spectra does not converge (with what to try).
Eigenbasis laplacianEigenpairs(const SparseMatrix& laplacian, const SparseMatrix& mass,
                               const EigenpairOptions& options = {});

// M-orthonormality error max |Phi^T M Phi - I| and largest relative residual (as in
// EigenpairSummary) of a basis; used by the solver's summary and by tests.
double orthonormalityError(const Eigen::MatrixXd& eigenvectors, const SparseMatrix& mass);
double maxRelativeResidual(const Eigen::VectorXd& eigenvalues, const Eigen::MatrixXd& eigenvectors,
                           const SparseMatrix& laplacian, const SparseMatrix& mass);

// The Lanczos subspace size of one shift-invert run for count pairs of a #V-vertex shape:
// requested (EigenpairOptions::subspace_size, 0 for the default max(2 count + 1,
// count + 32)), raised to count + 2 and capped at #V.
int lanczosSubspaceSize(int requested, int count, int num_vertices);

}  // namespace humanfit
