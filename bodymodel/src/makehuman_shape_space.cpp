#include "makehuman_shape_space.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "humanfit/core/error.h"
#include "humanfit/core/parallel_for.h"

namespace humanfit {
namespace makehuman {

Eigen::VectorXd meanOfRows(const Eigen::MatrixXf& bodies) {
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(bodies.cols());
  for (Eigen::Index s = 0; s < bodies.rows(); ++s) sum += bodies.row(s).transpose().cast<double>();
  return sum / static_cast<double>(std::max<Eigen::Index>(1, bodies.rows()));
}

ShapeSpace computeShapeSpace(const Eigen::MatrixXf& bodies, int num_components) {
  const Eigen::Index count = bodies.rows();
  const Eigen::Index dimension = bodies.cols();
  if (count < 2 || num_components < 1 || num_components > count - 1) {
    throw Error("shape space: need at least num_components + 1 bodies, got " + std::to_string(count) + " bodies for " +
                std::to_string(num_components) + " components");
  }
  ShapeSpace space;
  space.mean = meanOfRows(bodies);

  // Gram matrix G = X X^T of the centred rows X, accumulated over column blocks in double
  // precision; each of the two threads sums its own half of the blocks.
  const Eigen::Index block = 2048;
  const int num_blocks = static_cast<int>((dimension + block - 1) / block);
  Eigen::MatrixXd gram_halves[2] = {Eigen::MatrixXd::Zero(count, count), Eigen::MatrixXd::Zero(count, count)};
  parallelFor(num_blocks, 1, [&](int begin, int end) {
    Eigen::MatrixXd& gram = gram_halves[begin == 0 ? 0 : 1];
    for (int b = begin; b < end; ++b) {
      const Eigen::Index first = b * block;
      const Eigen::Index width = std::min(block, dimension - first);
      const Eigen::MatrixXd centred =
          bodies.middleCols(first, width).cast<double>().rowwise() - space.mean.segment(first, width).transpose();
      gram.selfadjointView<Eigen::Lower>().rankUpdate(centred);
    }
  });
  Eigen::MatrixXd gram = gram_halves[0] + gram_halves[1];
  gram.triangularView<Eigen::StrictlyUpper>() = gram.transpose();

  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(gram);
  if (solver.info() != Eigen::Success) throw Error("shape space: the eigen decomposition failed");
  const Eigen::VectorXd eigenvalues = solver.eigenvalues();  // increasing
  const double total_variance = gram.trace();

  // Principal direction k = X^T u_k / sqrt(lambda_k), with (lambda_k, u_k) the k-th
  // largest eigenpair of G. X^T U is formed block by block from the float rows.
  Eigen::MatrixXd eigenvectors(count, num_components);
  Eigen::VectorXd lambdas(num_components);
  for (int k = 0; k < num_components; ++k) {
    lambdas(k) = eigenvalues(count - 1 - k);
    eigenvectors.col(k) = solver.eigenvectors().col(count - 1 - k);
    if (!(lambdas(k) > 0.0)) {
      throw Error("shape space: component " + std::to_string(k) +
                  " has no variance; the population has too few distinct bodies");
    }
  }
  Eigen::MatrixXd directions(dimension, num_components);
  parallelFor(num_blocks, 1, [&](int begin, int end) {
    for (int b = begin; b < end; ++b) {
      const Eigen::Index first = b * block;
      const Eigen::Index width = std::min(block, dimension - first);
      const Eigen::MatrixXd centred =
          bodies.middleCols(first, width).cast<double>().rowwise() - space.mean.segment(first, width).transpose();
      directions.middleRows(first, width) = centred.transpose() * eigenvectors;
    }
  });
  // Unit directions, then two passes of modified Gram-Schmidt in double precision so
  // the columns are orthogonal to ~1e-15 despite the single-precision input.
  for (int k = 0; k < num_components; ++k) directions.col(k) /= std::sqrt(lambdas(k));
  for (int pass = 0; pass < 2; ++pass) {
    for (int k = 0; k < num_components; ++k) {
      for (int j = 0; j < k; ++j) directions.col(k) -= directions.col(j).dot(directions.col(k)) * directions.col(j);
      directions.col(k).normalize();
    }
  }
  space.standard_deviations = (lambdas / static_cast<double>(count - 1)).cwiseSqrt();
  space.explained_variance = lambdas / total_variance;
  space.directions = directions * space.standard_deviations.asDiagonal();
  return space;
}

}  // namespace makehuman
}  // namespace humanfit
