#include "humanfit/spectral/zoomout.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <optional>
#include <sstream>

#include "humanfit/core/error.h"
#include "humanfit/spectral/map_conversion.h"

namespace humanfit {
namespace {

// An evenly strided subset S of the source vertices, with their eigenvector rows and
// lumped masses (the mass matrix's row sums).
struct SampledSource {
  Eigen::MatrixXd eigenvectors;  // #S by k1
  Eigen::VectorXd masses;        // #S

  SampledSource(const Eigenbasis& source, const SparseMatrix& source_mass, int count, int k1)
      : eigenvectors(count, k1), masses(count) {
    const Eigen::Index num_source = source.eigenvectors.rows();
    const Eigen::VectorXd lumped = source_mass * Eigen::VectorXd::Ones(num_source);
    for (int n = 0; n < count; ++n) {
      const Eigen::Index i = static_cast<Eigen::Index>(static_cast<long long>(n) * num_source / count);
      eigenvectors.row(n) = source.eigenvectors.row(i).head(k1);
      masses[n] = lumped[i];
    }
  }

  // size by size C minimising sum_S m_i |Phi_s(i) C - Phi_t(pi(i))|^2: the normal equations
  // (Phi_S^T W Phi_S) C = Phi_S^T W Phi_t[pi], W = diag(m); on every vertex with
  // Phi^T M Phi = I this is functionalMapFromPointMap's C = Phi_s^T M Phi_t[pi].
  Eigen::MatrixXd functionalMap(const Eigen::VectorXi& map, const Eigen::MatrixXd& target_eigenvectors,
                                int size) const {
    Eigen::MatrixXd pulled(map.size(), size);
    for (Eigen::Index n = 0; n < map.size(); ++n) pulled.row(n) = target_eigenvectors.row(map[n]).head(size);
    const Eigen::MatrixXd weighted = masses.asDiagonal() * eigenvectors.leftCols(size);
    const Eigen::MatrixXd normal = weighted.transpose() * eigenvectors.leftCols(size);
    return normal.ldlt().solve(weighted.transpose() * pulled);
  }
};

}  // namespace

std::string ZoomOutResult::oneLine() const {
  std::ostringstream out;
  out << "ZoomOut to " << functional_map.rows() << " x " << functional_map.cols() << " in " << iterations
      << " iterations, " << seconds << " s";
  return out.str();
}

ZoomOutResult zoomOut(const Eigen::MatrixXd& initial_map, const Eigenbasis& source, const SparseMatrix& source_mass,
                      const Eigenbasis& target, const ZoomOutOptions& options, const ProgressCallback& progress) {
  validateZoomOutOptions(options);
  const auto start = std::chrono::steady_clock::now();
  const int k0 = static_cast<int>(initial_map.rows());
  const int k1 = options.final_size;
  if (initial_map.cols() != k0 || k0 < 1) {
    throw Error("zoomOut: the initial functional map must be square and non-empty, it is " +
                std::to_string(initial_map.rows()) + " x " + std::to_string(initial_map.cols()));
  }
  if (k1 < k0) {
    throw Error("zoomOut: final_size (" + std::to_string(k1) + ") must be >= the initial size (" + std::to_string(k0) +
                ")");
  }
  if (source.size() < k1 || target.size() < k1) {
    throw Error("zoomOut: final_size " + std::to_string(k1) + " needs that many eigenpairs, the bases have " +
                std::to_string(source.size()) + " (source) and " + std::to_string(target.size()) + " (target)");
  }
  const int num_source = static_cast<int>(source.eigenvectors.rows());
  std::optional<SampledSource> samples;
  if (options.sample_vertices > 0 && options.sample_vertices < num_source) {
    samples.emplace(source, source_mass, options.sample_vertices, k1);
  }
  const Eigen::MatrixXd& iterated_rows = samples ? samples->eigenvectors : source.eigenvectors;
  const auto functionalMapOf = [&](const Eigen::VectorXi& map, int size) {
    return samples ? samples->functionalMap(map, target.eigenvectors, size)
                   : functionalMapFromPointMap(map, source.eigenvectors, source_mass, size, target.eigenvectors, size);
  };
  ZoomOutResult result;
  result.functional_map = initial_map;
  Eigen::VectorXi map = pointMapFromFunctionalMap(result.functional_map, iterated_rows, target.eigenvectors);
  for (int size = k0; size < k1; ++result.iterations) {
    size = std::min(k1, size + options.step);
    result.functional_map = functionalMapOf(map, size);
    // Each step's map is near the last one's, which starts its search.
    map = pointMapFromFunctionalMap(result.functional_map, iterated_rows, target.eigenvectors, &map);
    if (progress) progress("ZoomOut", static_cast<double>(size - k0) / std::max(1, k1 - k0));
  }
  result.point_map = samples
                         ? pointMapFromFunctionalMap(result.functional_map, source.eigenvectors, target.eigenvectors)
                         : std::move(map);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace humanfit
