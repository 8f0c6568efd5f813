#include "humanfit/spectral/descriptors.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "humanfit/core/error.h"

namespace humanfit {
namespace {

// Index of lambda_1, the first eigenvalue that is not (numerically) zero.
int firstPositive(const Eigenbasis& basis, const std::string& context) {
  const int k = basis.size();
  if (k < 2) throw Error(context + ": the eigenbasis needs at least 2 eigenpairs, it has " + std::to_string(k));
  const double threshold = 1e-9 * basis.eigenvalues[k - 1];
  for (int i = 0; i < k; ++i) {
    if (basis.eigenvalues[i] > threshold) {
      if (i == k - 1) break;
      return i;
    }
  }
  throw Error(context + ": the eigenbasis has fewer than 2 non-zero eigenvalues; compute more eigenpairs");
}

// k by #scales: weights w(i, s) so that descriptor(x, s) = sum_i w(i, s) phi_i(x) phi_i(y).
Eigen::MatrixXd heatWeights(const Eigenbasis& basis, const DescriptorOptions& options, const std::string& context) {
  validateDescriptorOptions(options);
  const int first = firstPositive(basis, context);
  const int k = basis.size();
  const double t_min = 4 * std::log(10.0) / basis.eigenvalues[k - 1];
  const double t_max = 4 * std::log(10.0) / basis.eigenvalues[first];
  Eigen::MatrixXd weights = Eigen::MatrixXd::Zero(k, options.num_scales);
  for (int s = 0; s < options.num_scales; ++s) {
    const double fraction = options.num_scales == 1 ? 0.5 : static_cast<double>(s) / (options.num_scales - 1);
    const double t = std::exp(std::log(t_min) + fraction * (std::log(t_max) - std::log(t_min)));
    for (int i = first; i < k; ++i) weights(i, s) = std::exp(-basis.eigenvalues[i] * t);
  }
  return weights;
}

Eigen::MatrixXd waveWeights(const Eigenbasis& basis, const DescriptorOptions& options, const std::string& context) {
  validateDescriptorOptions(options);
  const int first = firstPositive(basis, context);
  const int k = basis.size();
  const double e_min = std::log(basis.eigenvalues[first]);
  const double e_max = std::log(basis.eigenvalues[k - 1]);
  const double sigma = options.variance_factor * (e_max - e_min) / options.num_scales;
  const double low = e_min + 2 * sigma, high = e_max - 2 * sigma;
  Eigen::MatrixXd weights = Eigen::MatrixXd::Zero(k, options.num_scales);
  for (int s = 0; s < options.num_scales; ++s) {
    const double fraction = options.num_scales == 1 ? 0.5 : static_cast<double>(s) / (options.num_scales - 1);
    const double e = low + fraction * (high - low);
    double total = 0;
    for (int i = first; i < k; ++i) {
      const double d = e - std::log(basis.eigenvalues[i]);
      weights(i, s) = std::exp(-d * d / (2 * sigma * sigma));
      total += weights(i, s);
    }
    if (total > 0) weights.col(s) /= total;
  }
  return weights;
}

Eigen::MatrixXd landmarkMaps(const Eigenbasis& basis, const std::vector<int>& landmarks, const Eigen::MatrixXd& weights,
                             const std::string& context) {
  const int num_vertices = static_cast<int>(basis.eigenvectors.rows());
  const int scales = static_cast<int>(weights.cols());
  Eigen::MatrixXd maps(num_vertices, static_cast<int>(landmarks.size()) * scales);
  for (std::size_t l = 0; l < landmarks.size(); ++l) {
    const int vertex = landmarks[l];
    if (vertex < 0 || vertex >= num_vertices) {
      throw Error(context + ": landmark " + std::to_string(l) + " is vertex " + std::to_string(vertex) +
                  " but the shape has " + std::to_string(num_vertices) + " vertices");
    }
    // Column s: Phi diag(w_s) phi(l).
    const Eigen::MatrixXd scaled = weights.array().colwise() * basis.eigenvectors.row(vertex).transpose().array();
    maps.middleCols(static_cast<int>(l) * scales, scales) = basis.eigenvectors * scaled;
  }
  return maps;
}

}  // namespace

Eigen::MatrixXd heatKernelSignature(const Eigenbasis& basis, const DescriptorOptions& options) {
  return basis.eigenvectors.cwiseAbs2() * heatWeights(basis, options, "heatKernelSignature");
}

Eigen::MatrixXd waveKernelSignature(const Eigenbasis& basis, const DescriptorOptions& options) {
  return basis.eigenvectors.cwiseAbs2() * waveWeights(basis, options, "waveKernelSignature");
}

Eigen::MatrixXd landmarkHeatKernelMaps(const Eigenbasis& basis, const std::vector<int>& landmarks,
                                       const DescriptorOptions& options) {
  return landmarkMaps(basis, landmarks, heatWeights(basis, options, "landmarkHeatKernelMaps"),
                      "landmarkHeatKernelMaps");
}

Eigen::MatrixXd landmarkWaveKernelMaps(const Eigenbasis& basis, const std::vector<int>& landmarks,
                                       const DescriptorOptions& options) {
  return landmarkMaps(basis, landmarks, waveWeights(basis, options, "landmarkWaveKernelMaps"),
                      "landmarkWaveKernelMaps");
}

Eigen::MatrixXd unitMassNormColumns(const Eigen::MatrixXd& functions, const SparseMatrix& mass) {
  Eigen::MatrixXd result = functions;
  const Eigen::MatrixXd weighted = mass * functions;
  for (int c = 0; c < functions.cols(); ++c) {
    const double norm = std::sqrt(std::max(0.0, functions.col(c).dot(weighted.col(c))));
    if (norm > 0) result.col(c) /= norm;
  }
  return result;
}

Eigen::MatrixXd projectOntoBasis(const Eigen::MatrixXd& eigenvectors, const SparseMatrix& mass,
                                 const Eigen::MatrixXd& functions) {
  if (functions.rows() != eigenvectors.rows() || mass.rows() != eigenvectors.rows()) {
    throw Error("projectOntoBasis: " + std::to_string(functions.rows()) + " function values per column, " +
                std::to_string(eigenvectors.rows()) + " basis rows and a " + std::to_string(mass.rows()) +
                "-row mass matrix; all must be #V");
  }
  return eigenvectors.transpose() * (mass * functions);
}

}  // namespace humanfit
