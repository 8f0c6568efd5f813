#include "humanfit/spectral/zoomout.h"

#include <algorithm>
#include <chrono>
#include <sstream>

#include "humanfit/core/error.h"
#include "humanfit/spectral/map_conversion.h"

namespace humanfit {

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
  ZoomOutResult result;
  result.functional_map = initial_map;
  int size = k0;
  Eigen::VectorXi map = pointMapFromFunctionalMap(result.functional_map, source.eigenvectors, target.eigenvectors);
  while (size < k1) {
    const int next = std::min(k1, size + options.step);
    result.functional_map =
        functionalMapFromPointMap(map, source.eigenvectors, source_mass, next, target.eigenvectors, next);
    // Each step's map is near the last one's, which starts its search.
    map = pointMapFromFunctionalMap(result.functional_map, source.eigenvectors, target.eigenvectors, &map);
    size = next;
    ++result.iterations;
    if (progress) progress("ZoomOut", static_cast<double>(size - k0) / std::max(1, k1 - k0));
  }
  result.point_map = std::move(map);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace humanfit
