#include "humanfit/spectral/eigenpairs.h"

#include <Eigen/SparseCholesky>
#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymGEigsShiftSolver.h>
#include <algorithm>
#include <chrono>
#include <numeric>
#include <sstream>

#include "humanfit/core/error.h"

namespace humanfit {
namespace {

// y = (L - sigma M)^-1 x by a SimplicialLDLT factorisation: the OpType interface of
// Spectra's SymGEigsShiftSolver in ShiftInvert mode.
class LdltShiftInvert {
 public:
  using Scalar = double;
  LdltShiftInvert(const SparseMatrix& laplacian, const SparseMatrix& mass)
      : laplacian_(laplacian), mass_(mass) {}
  Eigen::Index rows() const { return laplacian_.rows(); }
  Eigen::Index cols() const { return laplacian_.cols(); }
  void set_shift(double sigma) {
    const SparseMatrix shifted = laplacian_ - sigma * mass_;
    solver_.compute(shifted);
    if (solver_.info() != Eigen::Success) {
      throw Error("laplacianEigenpairs: the sparse Cholesky factorisation of L - sigma M (sigma = " +
                  std::to_string(sigma) + ") failed: L must be symmetric positive semi-definite and M "
                  "positive definite (check for NaN coordinates or a Laplacian with the wrong sign)");
    }
  }
  void perform_op(const double* x_in, double* y_out) const {
    Eigen::Map<const Eigen::VectorXd> x(x_in, rows());
    Eigen::Map<Eigen::VectorXd> y(y_out, rows());
    y.noalias() = solver_.solve(x);
  }

 private:
  const SparseMatrix& laplacian_;
  const SparseMatrix& mass_;
  Eigen::SimplicialLDLT<SparseMatrix> solver_;
};

double l1Norm(const SparseMatrix& matrix) {
  double norm = 0;
  for (int column = 0; column < matrix.outerSize(); ++column) {
    double sum = 0;
    for (SparseMatrix::InnerIterator it(matrix, column); it; ++it) sum += std::abs(it.value());
    norm = std::max(norm, sum);
  }
  return norm;
}

}  // namespace

std::string EigenpairSummary::oneLine() const {
  std::ostringstream out;
  out << count << " eigenpairs in " << seconds << " s (" << iterations << " restarts, " << operator_applications
      << " solves, sigma " << shift << "), M-orthonormality error " << max_orthonormality_error
      << ", max relative residual " << max_relative_residual;
  return out.str();
}

double orthonormalityError(const Eigen::MatrixXd& eigenvectors, const SparseMatrix& mass) {
  const Eigen::MatrixXd gram = eigenvectors.transpose() * (mass * eigenvectors);
  return (gram - Eigen::MatrixXd::Identity(gram.rows(), gram.cols())).cwiseAbs().maxCoeff();
}

double maxRelativeResidual(const Eigen::VectorXd& eigenvalues, const Eigen::MatrixXd& eigenvectors,
                           const SparseMatrix& laplacian, const SparseMatrix& mass) {
  const double scale = l1Norm(laplacian);
  const Eigen::MatrixXd residual =
      laplacian * eigenvectors - (mass * eigenvectors) * eigenvalues.asDiagonal();
  double worst = 0;
  for (int i = 0; i < eigenvectors.cols(); ++i) {
    worst = std::max(worst, residual.col(i).norm() / (scale * eigenvectors.col(i).norm()));
  }
  return worst;
}

Eigenbasis laplacianEigenpairs(const SparseMatrix& laplacian, const SparseMatrix& mass,
                               const EigenpairOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const int n = static_cast<int>(laplacian.rows());
  if (laplacian.cols() != n || mass.rows() != n || mass.cols() != n) {
    throw Error("laplacianEigenpairs: L is " + std::to_string(laplacian.rows()) + "x" +
                std::to_string(laplacian.cols()) + " and M is " + std::to_string(mass.rows()) + "x" +
                std::to_string(mass.cols()) + "; both must be #V by #V");
  }
  const int count = options.count;
  if (count < 1 || count >= n) {
    throw Error("laplacianEigenpairs: asked for " + std::to_string(count) + " eigenpairs of a " +
                std::to_string(n) + "-vertex shape; ask for 1 to " + std::to_string(n - 1));
  }
  double ratio_sum = 0;
  for (int v = 0; v < n; ++v) {
    const double m = mass.coeff(v, v);
    if (!(m > 0)) {
      throw Error("laplacianEigenpairs: vertex " + std::to_string(v) + " has mass " + std::to_string(m) +
                  ": it is referenced by no face (or only by degenerate faces); remove unreferenced "
                  "vertices before computing eigenpairs");
    }
    ratio_sum += laplacian.coeff(v, v) / m;
  }
  const double mean_ratio = ratio_sum / n;
  const double sigma = -options.relative_shift * (mean_ratio > 0 ? mean_ratio : 1.0);

  LdltShiftInvert op(laplacian, mass);
  Spectra::SparseSymMatProd<double> mass_op(mass);
  int subspace = options.subspace_size > 0 ? options.subspace_size : std::max(2 * count + 1, count + 32);
  subspace = std::min(std::max(subspace, count + 2), n);
  if (subspace <= count) {
    throw Error("laplacianEigenpairs: " + std::to_string(count) + " eigenpairs of a " + std::to_string(n) +
                "-vertex shape leave no room for the Lanczos subspace; ask for fewer than " +
                std::to_string(n - 1));
  }
  Spectra::SymGEigsShiftSolver<LdltShiftInvert, Spectra::SparseSymMatProd<double>, Spectra::GEigsMode::ShiftInvert>
      solver(op, mass_op, count, subspace, sigma);
  solver.init();
  // In shift-invert mode the wanted eigenvalues (nearest sigma) are the largest in magnitude
  // of the transformed operator.
  solver.compute(Spectra::SortRule::LargestMagn, options.max_iterations, options.tolerance,
                 Spectra::SortRule::SmallestAlge);
  if (solver.info() != Spectra::CompInfo::Successful) {
    throw Error("laplacianEigenpairs: Spectra did not converge to " + std::to_string(count) +
                " eigenpairs within " + std::to_string(options.max_iterations) + " restarts (subspace " +
                std::to_string(subspace) + ", tolerance " + std::to_string(options.tolerance) +
                "); try a larger EigenpairOptions::subspace_size or max_iterations, a looser tolerance, "
                "or clean the mesh (tiny disconnected pieces create many near-zero eigenvalues)");
  }
  const Eigen::VectorXd values = solver.eigenvalues();
  const Eigen::MatrixXd vectors = solver.eigenvectors();
  std::vector<int> order(count);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return values[a] < values[b]; });

  Eigenbasis basis;
  basis.eigenvalues.resize(count);
  basis.eigenvectors.resize(n, count);
  for (int i = 0; i < count; ++i) {
    basis.eigenvalues[i] = values[order[i]];
    Eigen::VectorXd phi = vectors.col(order[i]);
    Eigen::Index largest = 0;
    phi.cwiseAbs().maxCoeff(&largest);
    if (phi[largest] < 0) phi = -phi;
    basis.eigenvectors.col(i) = phi;
  }
  basis.summary.count = count;
  basis.summary.iterations = static_cast<int>(solver.num_iterations());
  basis.summary.operator_applications = static_cast<int>(solver.num_operations());
  basis.summary.shift = sigma;
  basis.summary.max_orthonormality_error = orthonormalityError(basis.eigenvectors, mass);
  basis.summary.max_relative_residual = maxRelativeResidual(basis.eigenvalues, basis.eigenvectors, laplacian, mass);
  basis.summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return basis;
}

}  // namespace humanfit
