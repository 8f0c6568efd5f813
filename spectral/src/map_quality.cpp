#include "humanfit/spectral/map_quality.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "humanfit/core/error.h"
#include "humanfit/core/mesh_area.h"
#include "humanfit/core/parallel_for.h"
#include "humanfit/core/statistics.h"
#include "humanfit/spectral/cotangent_laplacian.h"
#include "humanfit/spectral/geodesic_distance.h"

namespace humanfit {

std::string MapQuality::oneLine() const {
  std::ostringstream out;
  out << "mean geodesic error " << mean_error << " (median " << median_error << ", max " << max_error
      << ") x sqrt(area), " << 100 * exact_fraction << "% exact";
  return out.str();
}

namespace {

MapQuality geodesicError(const EdgeGraph& graph, double target_area, const Eigen::VectorXi& point_map,
                         const Eigen::VectorXi& ground_truth) {
  if (point_map.size() != ground_truth.size() || point_map.size() == 0) {
    throw Error("mapGeodesicError: the map has " + std::to_string(point_map.size()) + " entries, the ground truth " +
                std::to_string(ground_truth.size()) + "; they must be equal and non-zero");
  }
  const int n = static_cast<int>(point_map.size());
  std::vector<double> errors(n);
  parallelFor(n, 256, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) errors[i] = graph.distance(point_map[i], ground_truth[i]);
  });
  MapQuality quality;
  quality.target_area = target_area;
  const double scale = 1.0 / std::sqrt(quality.target_area);
  double sum = 0;
  int exact = 0;
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(errors[i])) {
      throw Error("mapGeodesicError: source vertex " + std::to_string(i) + " maps to target vertex " +
                  std::to_string(point_map[i]) + ", which is not connected to its true vertex " +
                  std::to_string(ground_truth[i]));
    }
    errors[i] *= scale;
    sum += errors[i];
    if (point_map[i] == ground_truth[i]) ++exact;
  }
  quality.mean_error = sum / n;
  quality.exact_fraction = static_cast<double>(exact) / n;
  quality.max_error = *std::max_element(errors.begin(), errors.end());
  quality.median_error = median(std::move(errors));
  return quality;
}

}  // namespace

MapQuality mapGeodesicError(const TriangleMesh& target, const Eigen::VectorXi& point_map,
                            const Eigen::VectorXi& ground_truth) {
  return geodesicError(EdgeGraph(target), surfaceArea(target), point_map, ground_truth);
}

MapQuality mapGeodesicError(SpectralShape& target, const Eigen::VectorXi& point_map,
                            const Eigen::VectorXi& ground_truth) {
  if (!target.isPointCloud()) return mapGeodesicError(target.mesh(), point_map, ground_truth);
  TriangleMesh graph_mesh;
  graph_mesh.vertices = target.mesh().vertices;
  graph_mesh.faces = target.pointCloudOperators().triangles;
  return geodesicError(EdgeGraph(graph_mesh), target.area(), point_map, ground_truth);
}

}  // namespace humanfit
