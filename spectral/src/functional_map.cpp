#include "humanfit/spectral/functional_map.h"

#include <Eigen/Dense>
#include <sstream>

#include "humanfit/core/error.h"
#include "humanfit/spectral/descriptors.h"

namespace humanfit {
namespace {

// D = Phi^T M diag(f) Phi, k by k (M lumped or full; for a full M, diag(f) M is used).
Eigen::MatrixXd multiplicationOperator(const Eigen::MatrixXd& eigenvectors, const SparseMatrix& mass,
                                       const Eigen::VectorXd& function) {
  const Eigen::MatrixXd weighted = mass * eigenvectors;
  return eigenvectors.transpose() * (function.asDiagonal() * weighted);
}

// The normal matrix of sum w ||C X - Y C||^2 over vec(C) (column-major, C is ks by kt):
// vec(C X) = (X^T kron I) vec(C) and vec(Y C) = (I kron Y) vec(C), so each term adds
//   w [ (X X^T) kron I - X kron Y - X^T kron Y^T + I kron (Y^T Y) ].
class CommutatorNormalMatrix {
 public:
  CommutatorNormalMatrix(int ks, int kt)
      : ks_(ks),
        kt_(kt),
        matrix_(Eigen::MatrixXd::Zero(ks * kt, ks * kt)),
        target_squares_(Eigen::MatrixXd::Zero(kt, kt)),
        source_squares_(Eigen::MatrixXd::Zero(ks, ks)) {}

  // x: kt by kt (target side), y: ks by ks (source side).
  void add(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, double weight) {
    target_squares_ += weight * x * x.transpose();
    source_squares_ += weight * y.transpose() * y;
    const Eigen::MatrixXd y_transposed = y.transpose();
    for (int q = 0; q < kt_; ++q) {
      for (int p = 0; p < kt_; ++p)
        matrix_.block(p * ks_, q * ks_, ks_, ks_) -= weight * (x(p, q) * y + x(q, p) * y_transposed);
    }
  }

  Eigen::MatrixXd matrix() const {
    Eigen::MatrixXd result = matrix_;
    for (int q = 0; q < kt_; ++q) {
      for (int p = 0; p < kt_; ++p)
        result.block(p * ks_, q * ks_, ks_, ks_).diagonal().array() += target_squares_(p, q);
      result.block(q * ks_, q * ks_, ks_, ks_) += source_squares_;
    }
    return result;
  }

 private:
  int ks_, kt_;
  Eigen::MatrixXd matrix_;
  Eigen::MatrixXd target_squares_;
  Eigen::MatrixXd source_squares_;
};

void requireOrientationOperators(const OrientationOperatorPairs* orientation, int count, int ks, int kt) {
  if (orientation == nullptr) {
    throw Error(
        "estimateFunctionalMap: orientation_weight > 0 needs the orientation operators (orientationOperators "
        "of each shape); pass them, or set orientation_weight = 0");
  }
  if (static_cast<int>(orientation->source.size()) != count || static_cast<int>(orientation->target.size()) != count) {
    throw Error("estimateFunctionalMap: " + std::to_string(orientation->source.size()) + " source and " +
                std::to_string(orientation->target.size()) + " target orientation operators for " +
                std::to_string(count) + " descriptor columns; give one pair per column");
  }
  for (int f = 0; f < count; ++f) {
    if (orientation->source[f].rows() != ks || orientation->source[f].cols() != ks ||
        orientation->target[f].rows() != kt || orientation->target[f].cols() != kt) {
      throw Error("estimateFunctionalMap: orientation operator pair " + std::to_string(f) + " is " +
                  std::to_string(orientation->source[f].rows()) + " x " +
                  std::to_string(orientation->source[f].cols()) + " and " +
                  std::to_string(orientation->target[f].rows()) + " x " +
                  std::to_string(orientation->target[f].cols()) + "; the bases have " + std::to_string(ks) + " and " +
                  std::to_string(kt) + " functions");
    }
  }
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
                                      FunctionalMapSummary* summary, const OrientationOperatorPairs* orientation) {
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
  const Eigen::MatrixXd source_functions = unitMassNormColumns(source_descriptors, source_mass);
  const Eigen::MatrixXd target_functions = unitMassNormColumns(target_descriptors, target_mass);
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
  double energy = 0;
  if (options.descriptor_commutativity_weight == 0 && options.orientation_weight == 0) {
    // Row i: c_i (B B^T + w_l diag(difference_i)) = A_i B^T.
    for (int i = 0; i < ks; ++i) {
      Eigen::MatrixXd system = bbt;
      system.diagonal() += options.laplacian_commutativity_weight * difference.row(i).transpose();
      c.row(i) = system.ldlt().solve(abt.row(i).transpose()).transpose();
    }
    energy = options.descriptor_weight * (c * b - a).squaredNorm() +
             options.laplacian_commutativity_weight * (difference.array() * c.array().square()).sum();
  } else {
    const int n = ks * kt;
    if (n > 6400) {
      throw Error("estimateFunctionalMap: commutativity terms with " + std::to_string(ks) + " x " + std::to_string(kt) +
                  " basis functions need a " + std::to_string(n) +
                  "-unknown dense system; estimate at k <= 80 and refine with ZoomOut, or set "
                  "descriptor_commutativity_weight = orientation_weight = 0");
    }
    CommutatorNormalMatrix normal(ks, kt);
    for (int f = 0; f < d && options.descriptor_commutativity_weight > 0; ++f) {
      const Eigen::MatrixXd ds = multiplicationOperator(source.eigenvectors, source_mass, source_functions.col(f));
      const Eigen::MatrixXd dt = multiplicationOperator(target.eigenvectors, target_mass, target_functions.col(f));
      normal.add(0.5 * (dt + dt.transpose()), 0.5 * (ds + ds.transpose()), options.descriptor_commutativity_weight);
    }
    if (options.orientation_weight > 0) {
      requireOrientationOperators(orientation, d, ks, kt);
      for (int f = 0; f < d; ++f) {
        const double scale = 0.5 * (orientation->source[f].norm() + orientation->target[f].norm());
        if (scale > 0)
          normal.add(orientation->target[f] / scale, orientation->source[f] / scale, options.orientation_weight);
      }
    }
    Eigen::MatrixXd system = normal.matrix();
    for (int q = 0; q < kt; ++q) {
      for (int p = 0; p < kt; ++p) system.block(p * ks, q * ks, ks, ks).diagonal().array() += bbt(p, q);
    }
    for (int j = 0; j < kt; ++j) {
      for (int i = 0; i < ks; ++i)
        system(j * ks + i, j * ks + i) += options.laplacian_commutativity_weight * difference(i, j);
    }
    const Eigen::VectorXd rhs = Eigen::Map<const Eigen::VectorXd>(abt.data(), n);
    const Eigen::VectorXd solution = system.ldlt().solve(rhs);
    c = Eigen::Map<const Eigen::MatrixXd>(solution.data(), ks, kt);
    energy = solution.dot(system * solution) - 2 * rhs.dot(solution) + options.descriptor_weight * a.squaredNorm();
  }
  if (options.orthogonal) {
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(c, Eigen::ComputeThinU | Eigen::ComputeThinV);
    c = svd.matrixU() * svd.matrixV().transpose();
  }
  if (summary != nullptr) {
    summary->num_descriptors = d;
    summary->descriptor_residual = (c * b - a).norm() / std::max(a.norm(), 1e-300);
    summary->energy = energy;
  }
  return c;
}

}  // namespace humanfit
