#pragma once
// Quality of a point-to-point map against a known ground truth: the geodesic distance on
// the target between the mapped and the true vertex, normalised by sqrt(target area)
// (the usual measure of shape-correspondence benchmarks, e.g. Kim et al. 2011).
// Geodesics are edge-graph (Dijkstra) distances, exact on edges, a slight over-estimate
// of the surface geodesic.

#include <Eigen/Core>
#include <string>

#include "humanfit/core/mesh.h"
#include "humanfit/spectral/spectral_shape.h"

namespace humanfit {

struct MapQuality {
  double mean_error = 0;  // mean geodesic error / sqrt(target area)
  double median_error = 0;
  double max_error = 0;
  double exact_fraction = 0;  // fraction of vertices mapped to exactly the true vertex
  double target_area = 0;
  std::string oneLine() const;
};

// Inputs:
//   target        the target mesh
//   point_map     #V_s target vertices (the map under test)
//   ground_truth  #V_s target vertices (the true map)
// Throws humanfit::Error on mismatched sizes, indices out of range, or unreachable pairs
// (the target has several components and a vertex went to the wrong one).
MapQuality mapGeodesicError(const TriangleMesh& target, const Eigen::VectorXi& point_map,
                            const Eigen::VectorXi& ground_truth);

// The same on a target shape: a mesh shape as above; a point-cloud shape
// (SpectralShape::fromPointCloud) through the edges of its local triangles
// (point_cloud_laplacian.h), normalised by sqrt(target.area()). Throws as above.
MapQuality mapGeodesicError(SpectralShape& target, const Eigen::VectorXi& point_map,
                            const Eigen::VectorXi& ground_truth);

}  // namespace humanfit
