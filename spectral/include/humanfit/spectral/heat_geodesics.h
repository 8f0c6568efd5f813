#pragma once
// Geodesic distances by the heat method (Crane, Weischedel and Wardetzky 2013, "Geodesics in
// Heat", ACM Transactions on Graphics 32(5); their Algorithm 1 with the discretisation of
// their section 3.2):
//
//   I.   heat flow for a short time t, one backward Euler step:  (M + t L) u = delta_sources
//        (M lumped barycentric mass, L the PSD cotangent stiffness, t = time_factor h^2 with
//        h the mean edge length; the paper recommends t = h^2);
//   II.  per triangle, the normalised negative gradient X = -grad u / |grad u|, where
//        grad u = sum_i u_i (N x e_i) / (2 A) (e_i the edge opposite corner i, taken
//        counter-clockwise about N);
//   III. the Poisson problem L phi = b with the integrated divergence
//        b_i = sum_f A_f X_f . grad psi_i (the paper's cotangent divergence, with the sign of
//        our PSD L), then phi shifted so that the smallest value at a source of each
//        connected component is 0.
//
// The two sparse Cholesky factorisations (SimplicialLDLT of M + t L and of L + eps M, eps
// tiny: L is singular by the constants of each component, b sums to zero on each
// component, and the constant it adds is removed by the shift) are computed once in the
// constructor; every distances() call reuses them (two back-substitutions per query).
//
// All of this runs on a weighted triangle soup: each triangle's contribution to M, L, the
// gradient and the divergence is multiplied by its weight. A mesh is the soup of its faces
// with weight 1. A point cloud is the soup of its local Delaunay triangles weighted 1/3 per
// appearance (point_cloud_laplacian.h): the heat method runs on the same union of local
// triangulations from which Sharp and Crane 2020 build their point-cloud Laplacian.
// Gradients live on those local triangles, so no per-point least-squares gradient is
// needed, and L, grad and div stay one finite-element discretisation (as on a mesh).
//
// Boundaries get the natural (Neumann) conditions only; Crane et al.'s average with a
// Dirichlet solve is not done, so distances bend slightly near a boundary.
// Vertices of a component containing no source get +infinity.

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <vector>

#include "humanfit/core/mesh.h"
#include "humanfit/spectral/cotangent_laplacian.h"
#include "humanfit/spectral/point_cloud_laplacian.h"

namespace humanfit {

struct HeatGeodesicOptions {
  // t = time_factor * h^2, h the mean edge length of the (kept) triangles. Larger is smoother
  // and less accurate near the sources; 1 is the paper's choice.
  double time_factor = 1.0;
  // Triangles with quality below this are left out (as LaplacianOptions::minimum_face_quality).
  double minimum_face_quality = 1e-12;
};

// Checks time_factor finite and > 0 and minimum_face_quality in [0, 1]; throws
// humanfit::Error naming the field. The HeatGeodesics constructors call it.
void validateHeatGeodesicOptions(const HeatGeodesicOptions& options);

class HeatGeodesics {
 public:
  // On a triangle mesh (faces weighted 1).
  // Throws humanfit::Error on a face index out of range, a non-finite vertex, a vertex in no
  // kept face (its index is named), bad options, or a failed factorisation.
  explicit HeatGeodesics(const TriangleMesh& mesh, const HeatGeodesicOptions& options = {});
  // On a point cloud, through its local triangles (pointCloudLaplacian with laplacian_options;
  // options.minimum_face_quality is replaced by laplacian_options.minimum_face_quality).
  // Throws as pointCloudLaplacian and as the mesh constructor.
  HeatGeodesics(const PointCloud& cloud, const PointCloudLaplacianOptions& laplacian_options,
                const HeatGeodesicOptions& options = {});
  // On a weighted triangle soup (vertices #V by 3, triangles #T by 3, weights #T, > 0).
  HeatGeodesics(const Points& vertices, const Triangles& triangles, const Eigen::VectorXd& weights,
                const HeatGeodesicOptions& options = {});

  int numVertices() const { return static_cast<int>(vertices_.rows()); }
  double time() const { return time_; }
  double meanEdgeLength() const { return mean_edge_length_; }

  // Geodesic distance from the nearest of `sources` to every vertex, #V entries (metres);
  // +infinity on components without a source. Safe to call from several threads at once.
  // Throws humanfit::Error on an empty list or a source out of range (named).
  Eigen::VectorXd distances(const std::vector<int>& sources) const;

 private:
  HeatGeodesics(const Points& points, const PointCloudOperators& operators, const HeatGeodesicOptions& options);

  Points vertices_;
  Triangles triangles_;  // kept triangles only
  Eigen::VectorXd weights_;
  Eigen::Matrix<double, Eigen::Dynamic, 9> corner_gradients_;  // per triangle, grad psi_0..2 (3D each)
  Eigen::VectorXd weighted_areas_;                             // weight * area per triangle
  Eigen::VectorXi component_;                                  // connected component of each vertex
  int num_components_ = 0;
  double time_ = 0;
  double mean_edge_length_ = 0;
  Eigen::SimplicialLDLT<SparseMatrix> heat_solver_;
  Eigen::SimplicialLDLT<SparseMatrix> poisson_solver_;
};

// One-shot conveniences (they build a HeatGeodesics; reuse the class for several queries).
Eigen::VectorXd heatGeodesicDistances(const TriangleMesh& mesh, const std::vector<int>& sources,
                                      const HeatGeodesicOptions& options = {});
Eigen::VectorXd heatGeodesicDistances(const PointCloud& cloud, const std::vector<int>& sources,
                                      const PointCloudLaplacianOptions& laplacian_options = {},
                                      const HeatGeodesicOptions& options = {});

}  // namespace humanfit
