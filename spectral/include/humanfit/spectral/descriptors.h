#pragma once
// Spectral point descriptors, computed from an eigenbasis (Phi #V by k, lambda k):
//   heat kernel signature  HKS(x, t) = sum_i exp(-lambda_i t) phi_i(x)^2
//     (Sun, Ovsjanikov, Guibas 2009), times log-spaced in [4 ln 10 / lambda_k, 4 ln 10 / lambda_1];
//   wave kernel signature  WKS(x, e) = sum_i phi_i(x)^2 g_e(lambda_i) / sum_i g_e(lambda_i),
//     g_e(lambda) = exp(-(e - log lambda)^2 / (2 s^2)) (Aubry, Schlickewei, Cremers 2011),
//     energies e evenly spaced in [log lambda_1 + 2s, log lambda_k - 2s],
//     s = variance_factor * (log lambda_k - log lambda_1) / #energies;
//   landmark kernel maps   the same kernels with one end at a landmark vertex l:
//     HK_l(x, t) = sum_i exp(-lambda_i t) phi_i(x) phi_i(l), WK_l(x, e) likewise.
// lambda_1 is the first eigenvalue above 1e-9 lambda_k; pairs below it (constants) are
// left out. All are invariant to the signs of the eigenvectors.

#include <Eigen/Core>
#include <vector>

#include "humanfit/spectral/eigenpairs.h"

namespace humanfit {

struct DescriptorOptions {
  int num_scales = 100;          // times (HKS) or energies (WKS) per descriptor
  double variance_factor = 7.0;  // WKS bandwidth, in units of the energy spacing (Aubry et al.)
};

// Checks num_scales >= 1 and variance_factor finite and > 0; throws humanfit::Error naming
// the field. The descriptor functions below call it.
void validateDescriptorOptions(const DescriptorOptions& options);

// #V by num_scales.
Eigen::MatrixXd heatKernelSignature(const Eigenbasis& basis, const DescriptorOptions& options = {});
Eigen::MatrixXd waveKernelSignature(const Eigenbasis& basis, const DescriptorOptions& options = {});

// #V by (#landmarks * num_scales): the columns of landmark 0 first.
// Throws humanfit::Error when a landmark index is out of range (named).
Eigen::MatrixXd landmarkHeatKernelMaps(const Eigenbasis& basis, const std::vector<int>& landmarks,
                                       const DescriptorOptions& options = {});
Eigen::MatrixXd landmarkWaveKernelMaps(const Eigenbasis& basis, const std::vector<int>& landmarks,
                                       const DescriptorOptions& options = {});

// F with each column scaled to unit M-norm (columns of norm 0 left as they are).
Eigen::MatrixXd unitMassNormColumns(const Eigen::MatrixXd& functions, const SparseMatrix& mass);

// Coefficients Phi^T M F (k by #columns) of functions F (#V by #columns) in the basis.
Eigen::MatrixXd projectOntoBasis(const Eigen::MatrixXd& eigenvectors, const SparseMatrix& mass,
                                 const Eigen::MatrixXd& functions);

}  // namespace humanfit
