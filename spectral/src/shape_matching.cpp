#include "humanfit/spectral/shape_matching.h"

#include <algorithm>
#include <sstream>

#include "humanfit/core/error.h"
#include "humanfit/spectral/orientation_operator.h"

namespace humanfit {
namespace {

Eigen::MatrixXd everyNthColumn(const Eigen::MatrixXd& matrix, int step) {
  const int count = (static_cast<int>(matrix.cols()) + step - 1) / step;
  Eigen::MatrixXd result(matrix.rows(), count);
  for (int c = 0; c < count; ++c) result.col(c) = matrix.col(c * step);
  return result;
}

}  // namespace

Eigen::MatrixXd matchingDescriptors(const Eigenbasis& basis, const std::vector<int>& landmarks,
                                    const MatchOptions& options) {
  const Eigen::MatrixXd wks =
      everyNthColumn(waveKernelSignature(basis, options.descriptors), options.descriptor_subsample);
  if (landmarks.empty()) return wks;
  Eigen::MatrixXd result(wks.rows(), wks.cols() * (1 + static_cast<int>(landmarks.size())));
  result.leftCols(wks.cols()) = wks;
  for (std::size_t l = 0; l < landmarks.size(); ++l) {
    const Eigen::MatrixXd maps = everyNthColumn(landmarkWaveKernelMaps(basis, {landmarks[l]}, options.descriptors),
                                                options.descriptor_subsample);
    result.middleCols(wks.cols() * (1 + static_cast<int>(l)), wks.cols()) = maps;
  }
  return result;
}

std::string MatchResult::oneLine() const {
  std::ostringstream out;
  out << estimation.oneLine() << "; " << zoomout.oneLine();
  return out.str();
}

MatchResult matchShapes(SpectralShape& source, SpectralShape& target, const std::vector<std::pair<int, int>>& landmarks,
                        const MatchOptions& options, const ProgressCallback& progress) {
  validateMatchOptions(options);
  std::vector<int> source_landmarks, target_landmarks;
  for (std::size_t l = 0; l < landmarks.size(); ++l) {
    if (landmarks[l].first < 0 || landmarks[l].first >= source.numVertices() || landmarks[l].second < 0 ||
        landmarks[l].second >= target.numVertices()) {
      throw Error("matchShapes: landmark " + std::to_string(l) + " pairs source vertex " +
                  std::to_string(landmarks[l].first) + " with target vertex " + std::to_string(landmarks[l].second) +
                  "; the shapes have " + std::to_string(source.numVertices()) + " and " +
                  std::to_string(target.numVertices()) + " vertices");
    }
    source_landmarks.push_back(landmarks[l].first);
    target_landmarks.push_back(landmarks[l].second);
  }
  const bool oriented = options.functional_map.orientation_weight > 0;
  const Points source_normals = oriented ? outwardNormals(source) : Points();
  const Points target_normals = oriented ? outwardNormals(target) : Points();
  const int basis_size = std::max(options.final_size, options.descriptor_basis_size);
  if (progress) progress("source eigenpairs", -1);
  const Eigenbasis source_basis = source.eigenbasis(basis_size, options.eigenpairs);
  if (progress) progress("target eigenpairs", -1);
  const Eigenbasis target_basis = target.eigenbasis(basis_size, options.eigenpairs);
  if (progress) progress("descriptors", -1);
  const Eigen::MatrixXd source_descriptors =
      matchingDescriptors(truncateEigenbasis(source_basis, options.descriptor_basis_size), source_landmarks, options);
  const Eigen::MatrixXd target_descriptors =
      matchingDescriptors(truncateEigenbasis(target_basis, options.descriptor_basis_size), target_landmarks, options);
  MatchResult result;
  const Eigenbasis source_small = truncateEigenbasis(source_basis, options.initial_size);
  const Eigenbasis target_small = truncateEigenbasis(target_basis, options.initial_size);
  OrientationOperatorPairs orientation;
  if (oriented) {
    if (progress) progress("orientation operators", -1);
    orientation.source = orientationOperators(triangleGradients(source, source_normals), source_small.eigenvectors,
                                              source.mass(), source_descriptors);
    orientation.target = orientationOperators(triangleGradients(target, target_normals), target_small.eigenvectors,
                                              target.mass(), target_descriptors);
  }
  if (progress) progress("functional map", -1);
  result.initial_functional_map = estimateFunctionalMap(source_small, source.mass(), source.area(), source_descriptors,
                                                        target_small, target.mass(), target.area(), target_descriptors,
                                                        options.functional_map, &result.estimation, &orientation);
  ZoomOutOptions zoomout_options;
  zoomout_options.final_size = options.final_size;
  zoomout_options.step = options.zoomout_step;
  zoomout_options.sample_vertices = options.zoomout_sample_vertices;
  result.zoomout =
      zoomOut(result.initial_functional_map, source_basis, source.mass(), target_basis, zoomout_options, progress);
  result.functional_map = result.zoomout.functional_map;
  result.point_map = result.zoomout.point_map;
  return result;
}

}  // namespace humanfit
