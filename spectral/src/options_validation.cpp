// The validators of the spectral options (one per struct, declared next to it).

#include <algorithm>
#include <cmath>
#include <string>

#include "humanfit/core/error.h"
#include "humanfit/core/internal/option_checks.h"
#include "humanfit/spectral/cotangent_laplacian.h"
#include "humanfit/spectral/descriptors.h"
#include "humanfit/spectral/eigenpairs.h"
#include "humanfit/spectral/functional_map.h"
#include "humanfit/spectral/heat_geodesics.h"
#include "humanfit/spectral/point_cloud_laplacian.h"
#include "humanfit/spectral/shape_matching.h"
#include "humanfit/spectral/spectral_shape.h"
#include "humanfit/spectral/zoomout.h"

namespace humanfit {

using namespace option_checks;

void validateEigenpairOptions(const EigenpairOptions& options) {
  const std::string name = "EigenpairOptions";
  requireAtLeast(name, "count", options.count, 1);
  requirePositive(name, "relative_shift", options.relative_shift);
  requireAtLeast(name, "slice_size", options.slice_size, 0);
  requireAtLeast(name, "subspace_size", options.subspace_size, 0);
  requireAtLeast(name, "max_iterations", options.max_iterations, 1);
  requirePositive(name, "tolerance", options.tolerance);
}

void validateZoomOutOptions(const ZoomOutOptions& options) {
  requireAtLeast("ZoomOutOptions", "final_size", options.final_size, 1);
  requireAtLeast("ZoomOutOptions", "step", options.step, 1);
  requireAtLeast("ZoomOutOptions", "sample_vertices", options.sample_vertices, 0);
}

void validateDescriptorOptions(const DescriptorOptions& options) {
  requireAtLeast("DescriptorOptions", "num_scales", options.num_scales, 1);
  requirePositive("DescriptorOptions", "variance_factor", options.variance_factor);
}

void validateFunctionalMapOptions(const FunctionalMapOptions& options) {
  const std::string name = "FunctionalMapOptions";
  requireNonNegative(name, "descriptor_weight", options.descriptor_weight);
  requireNonNegative(name, "laplacian_commutativity_weight", options.laplacian_commutativity_weight);
  requireNonNegative(name, "descriptor_commutativity_weight", options.descriptor_commutativity_weight);
  requireNonNegative(name, "orientation_weight", options.orientation_weight);
}

void validateHeatGeodesicOptions(const HeatGeodesicOptions& options) {
  require(options.time_factor > 0 && std::isfinite(options.time_factor), "HeatGeodesicOptions", "time_factor",
          options.time_factor, "positive and finite");
  requireFraction("HeatGeodesicOptions", "minimum_face_quality", options.minimum_face_quality);
}

void validateLaplacianOptions(const LaplacianOptions& options) {
  requireFraction("LaplacianOptions", "minimum_face_quality", options.minimum_face_quality);
}

void validatePointCloudLaplacianOptions(const PointCloudLaplacianOptions& options) {
  if (options.neighbors < 4 || options.neighbors > 256) {
    throw Error("PointCloudLaplacianOptions.neighbors is " + std::to_string(options.neighbors) +
                "; use 4..256 (30 is typical)");
  }
  require(options.minimum_face_quality >= 0 && options.minimum_face_quality < 1, "PointCloudLaplacianOptions",
          "minimum_face_quality", options.minimum_face_quality, "in [0, 1)");
}

void validateSpectralShapeOptions(const SpectralShapeOptions& options) { validateLaplacianOptions(options.laplacian); }

void validateMatchOptions(const MatchOptions& options) {
  if (options.initial_size < 2 || options.final_size < options.initial_size || options.descriptor_basis_size < 2 ||
      options.descriptor_subsample < 1) {
    throw Error(
        "MatchOptions: need 2 <= initial_size <= final_size, descriptor_basis_size >= 2 and "
        "descriptor_subsample >= 1 (got initial_size " +
        std::to_string(options.initial_size) + ", final_size " + std::to_string(options.final_size) +
        ", descriptor_basis_size " + std::to_string(options.descriptor_basis_size) + ", descriptor_subsample " +
        std::to_string(options.descriptor_subsample) + ")");
  }
  requireAtLeast("MatchOptions", "zoomout_step", options.zoomout_step, 1);
  requireAtLeast("MatchOptions", "zoomout_sample_vertices", options.zoomout_sample_vertices, 0);
  validateDescriptorOptions(options.descriptors);
  validateFunctionalMapOptions(options.functional_map);
  EigenpairOptions eigenpairs = options.eigenpairs;
  eigenpairs.count = std::max(options.final_size, options.descriptor_basis_size);
  validateEigenpairOptions(eigenpairs);
}

}  // namespace humanfit
