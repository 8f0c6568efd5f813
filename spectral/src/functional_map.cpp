#include "humanfit/spectral/functional_map.h"

#include <Eigen/Dense>
#include <sstream>

#include "humanfit/core/error.h"
#include "humanfit/spectral/descriptors.h"

namespace humanfit {
namespace {

// Columns scaled to unit M-norm (columns of norm 0 left as they are).
Eigen::MatrixXd normalizedColumns(const Eigen::MatrixXd& functions, const SparseMatrix& mass) {
  Eigen::MatrixXd result = functions;
  const Eigen::MatrixXd weighted = mass * functions;
  for (int c = 0; c < functions.cols(); ++c) {
    const double norm = std::sqrt(std::max(0.0, functions.col(c).dot(weighted.col(c))));
    if (norm > 0) result.col(c) /= norm;
  }
  return result;
}

// D = Phi^T M diag(f) Phi, k by k (M lumped or full; for a full M, diag(f) M is used).
Eigen::MatrixXd multiplicationOperator(const Eigen::MatrixXd& eigenvectors, const SparseMatrix& mass,
                                       const Eigen::VectorXd& function) {
  const Eigen::MatrixXd weighted = mass * eigenvectors;
  return eigenvectors.transpose() * (function.asDiagonal() * weighted);
}

}  // namespace

std::string FunctionalMapSummary::oneLine() const {
  std::ostringstream out;
  out << "functional map from " << num_descriptors << " descriptors, relative descriptor residual "
      << descriptor_residual;
  return out.str();
}

Eigen::MatrixXd estimateFunctionalMap(const Eigenbasis& source, const SparseMatrix& source_mass, double source_area,
                                      const Eigen::MatrixXd& source_descriptors, const Eigenbasis& target,
                                      const SparseMatrix& target_mass, double target_area,
                                      const Eigen::MatrixXd& target_descriptors, const FunctionalMapOptions& options,
                                      FunctionalMapSummary* summary) {
  validateFunctionalMapOptions(options);
  const int ks = source.size(), kt = target.size();
  if (source_descriptors.cols() != target_descriptors.cols() || source_descriptors.cols() == 0) {
    throw Error("estimateFunctionalMap: " + std::to_string(source_descriptors.cols()) + " source and " +
                std::to_string(target_descriptors.cols()) +
                " target descriptor columns; they must be the same non-zero number");
  }
  if (source_descriptors.rows() != source.eigenvectors.rows() ||
      target_descriptors.rows() != target.eigenvectors.rows()) {
    throw Error("estimateFunctionalMap: descriptors need one row per vertex (source " +
                std::to_string(source.eigenvectors.rows()) + ", target " + std::to_string(target.eigenvectors.rows()) +
                ")");
  }
  const int d = static_cast<int>(source_descriptors.cols());
  const Eigen::MatrixXd source_functions = normalizedColumns(source_descriptors, source_mass);
  const Eigen::MatrixXd target_functions = normalizedColumns(target_descriptors, target_mass);
  const Eigen::MatrixXd a = projectOntoBasis(source.eigenvectors, source_mass, source_functions);  // ks by d
  const Eigen::MatrixXd b = projectOntoBasis(target.eigenvectors, target_mass, target_functions);  // kt by d

  // Squared eigenvalue differences (i source, j target) of the area-normalised spectra.
  Eigen::MatrixXd difference(ks, kt);
  for (int i = 0; i < ks; ++i) {
    for (int j = 0; j < kt; ++j) {
      const double delta = source.eigenvalues[i] * source_area - target.eigenvalues[j] * target_area;
      difference(i, j) = delta * delta;
    }
  }
  if (difference.norm() > 0) difference /= difference.norm();

  const Eigen::MatrixXd bbt = options.descriptor_weight * (b * b.transpose());  // kt by kt
  const Eigen::MatrixXd abt = options.descriptor_weight * (a * b.transpose());  // ks by kt
  Eigen::MatrixXd c(ks, kt);
  if (options.descriptor_commutativity_weight == 0) {
    // Row i: c_i (B B^T + w_l diag(difference_i)) = A_i B^T.
    for (int i = 0; i < ks; ++i) {
      Eigen::MatrixXd system = bbt;
      system.diagonal() += options.laplacian_commutativity_weight * difference.row(i).transpose();
      c.row(i) = system.ldlt().solve(abt.row(i).transpose()).transpose();
    }
  } else {
    const int n = ks * kt;
    if (n > 6400) {
      throw Error("estimateFunctionalMap: descriptor commutativity with " + std::to_string(ks) + " x " +
                  std::to_string(kt) + " basis functions needs a " + std::to_string(n) +
                  "-unknown dense system; estimate at k <= 80 and refine with ZoomOut, or set "
                  "descriptor_commutativity_weight = 0");
    }
    // vec is column-major: vec(C X) = (X^T kron I_s) vec(C), vec(Y C) = (I_t kron Y) vec(C).
    // sum_d ||C D_t - D_s C||^2 has normal matrix
    //   (sum D_t^2) kron I + I kron (sum D_s^2) - 2 sum_d D_t kron D_s   (D symmetric).
    Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(n, n);
    Eigen::MatrixXd source_squares = Eigen::MatrixXd::Zero(ks, ks);
    Eigen::MatrixXd target_squares = Eigen::MatrixXd::Zero(kt, kt);
    const double w = options.descriptor_commutativity_weight;
    for (int f = 0; f < d; ++f) {
      Eigen::MatrixXd ds = multiplicationOperator(source.eigenvectors, source_mass, source_functions.col(f));
      Eigen::MatrixXd dt = multiplicationOperator(target.eigenvectors, target_mass, target_functions.col(f));
      ds = 0.5 * (ds + ds.transpose());
      dt = 0.5 * (dt + dt.transpose());
      source_squares += ds * ds;
      target_squares += dt * dt;
      for (int q = 0; q < kt; ++q) {
        for (int p = 0; p < kt; ++p) normal.block(p * ks, q * ks, ks, ks) -= (2 * w * dt(p, q)) * ds;
      }
    }
    for (int q = 0; q < kt; ++q) {
      for (int p = 0; p < kt; ++p) {
        normal.block(p * ks, q * ks, ks, ks).diagonal().array() += w * target_squares(p, q) + bbt(p, q);
      }
      normal.block(q * ks, q * ks, ks, ks) += w * source_squares;
    }
    for (int j = 0; j < kt; ++j) {
      for (int i = 0; i < ks; ++i)
        normal(j * ks + i, j * ks + i) += options.laplacian_commutativity_weight * difference(i, j);
    }
    const Eigen::VectorXd rhs = Eigen::Map<const Eigen::VectorXd>(abt.data(), n);
    const Eigen::VectorXd solution = normal.ldlt().solve(rhs);
    c = Eigen::Map<const Eigen::MatrixXd>(solution.data(), ks, kt);
  }
  if (options.orthogonal) {
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(c, Eigen::ComputeThinU | Eigen::ComputeThinV);
    c = svd.matrixU() * svd.matrixV().transpose();
  }
  if (summary != nullptr) {
    summary->num_descriptors = d;
    summary->descriptor_residual = (c * b - a).norm() / std::max(a.norm(), 1e-300);
  }
  return c;
}

}  // namespace humanfit
