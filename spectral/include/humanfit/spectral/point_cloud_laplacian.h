#pragma once
// A Laplacian and a lumped mass matrix for a point cloud without faces, following the
// point-cloud construction of Sharp and Crane 2020, "A Laplacian for Nonmanifold Triangle
// Meshes" (Computer Graphics Forum 39(5), SGP 2020; the point-cloud Laplacian):
//
//   1. for each point p_i, its k nearest neighbours (core/kd_tree.h);
//   2. the neighbours are projected to the tangent plane at p_i (the given normal, else the
//      normal of a local PCA of the k neighbours: smallest-eigenvalue eigenvector of their
//      covariance);
//   3. the 1-ring of p_i in the Delaunay triangulation of the projected neighbourhood: the
//      neighbours whose half-planes bound the Voronoi cell of p_i (computed by clipping a
//      square with the bisector half-plane of each neighbour, Sutherland-Hodgman). Two
//      consecutive cell edges from neighbours j, l give the Delaunay triangle (i, j, l).
//      A triangle is kept only if its circumcircle lies within the k-neighbourhood
//      (circumcentre within half the projected k-th neighbour distance), since only then
//      is its empty-circle test decided by the points known; at the border of the cloud
//      this drops the sliver triangles of the convex hull (natural boundary);
//   4. the union of all these local triangles, a non-manifold triangle soup in which a
//      triangle appears up to three times (once per corner whose 1-ring contains it), each
//      appearance weighted 1/3 (in a consistent triangulation every triangle is in the
//      1-rings of its three corners, so the weights then sum to 1);
//   5. on that soup the usual cotangent stiffness (from the triangles' 3D edge lengths) and
//      the barycentric lumped mass (a third of each triangle's area per corner).
//
// Unlike Sharp and Crane we do not run intrinsic Delaunay flips on the tufted cover nor
// mollify the edge lengths: triangles whose quality (as in cotangent_laplacian.h) is below
// minimum_face_quality are dropped instead. Each triangle's 3x3 cotangent block is positive
// semi-definite, so L is symmetric PSD with zero row sums whatever the angles; negative
// off-diagonal weights (from obtuse local triangles) can occur and are counted.
//
// Sign convention as cotangent_laplacian.h: L is positive semi-definite, L phi = lambda M phi
// has lambda >= 0.

#include <Eigen/Core>

#include "humanfit/core/mesh.h"
#include "humanfit/spectral/cotangent_laplacian.h"

namespace humanfit {

struct PointCloudLaplacianOptions {
  // k: neighbours per point (the point itself not counted), 4..256; Sharp and Crane use 30.
  int neighbors = 30;
  // Use PointCloud::normals for the tangent planes when present (else local PCA).
  bool use_normals = true;
  // Local triangles with quality 4 sqrt(3) area / (sum of squared edges) below this are dropped.
  double minimum_face_quality = 1e-6;
};

// Checks neighbors in 4..256 and minimum_face_quality in [0, 1); throws humanfit::Error
// naming the field. pointCloudLaplacian calls it.
void validatePointCloudLaplacianOptions(const PointCloudLaplacianOptions& options);

struct PointCloudLaplacianSummary {
  int local_triangles = 0;        // distinct triangles in the union of the 1-rings
  int triangle_appearances = 0;   // sum over triangles of the number of 1-rings containing it
  int dropped_triangles = 0;      // below minimum_face_quality
  int negative_weight_edges = 0;  // edges whose summed cotangent weight is negative
  double mean_spacing = 0;        // mean distance to the nearest neighbour (metres)
};

// The triangle soup of step 4 with its weights (1/3 per appearance) and the operators.
struct PointCloudOperators {
  SparseMatrix laplacian;            // #P by #P, symmetric PSD, rows sum to zero
  SparseMatrix mass;                 // #P by #P diagonal, positive (square metres)
  Triangles triangles;               // #T by 3 point indices, each distinct triangle once
  Eigen::VectorXd triangle_weights;  // #T, (appearances) / 3, in {1/3, 2/3, 1}
  Points normals;                    // #P by 3 unit normals used for the tangent planes
  PointCloudLaplacianSummary summary;
};

// Inputs:
//   cloud    #P points (all finite), optional #P normals (used when options.use_normals)
//   options  see PointCloudLaplacianOptions
// Returns L, M and the local triangles (see the header comment).
// Throws humanfit::Error when the cloud has fewer than neighbors + 1 points, a point or
// normal is not finite or a normal is zero (index named), the normals' count is not #P,
// options are out of range, or a point ends up in no local triangle (zero mass; its index
// is named, with what to try).
PointCloudOperators pointCloudLaplacian(const PointCloud& cloud, const PointCloudLaplacianOptions& options = {});

// The cotangent Laplacian and barycentric lumped mass of a weighted triangle soup: each
// triangle's blocks multiplied by its weight (weights all 1 give cotangentLaplacian and
// massMatrix(Barycentric)). Triangles below minimum_face_quality are skipped.
// negative_weight_edges (optional) receives the number of edges whose summed weight is < 0.
// Throws humanfit::Error on a size mismatch or an index out of range.
SparseMatrix weightedCotangentLaplacian(const Points& vertices, const Triangles& triangles,
                                        const Eigen::VectorXd& weights, double minimum_face_quality,
                                        int* negative_weight_edges = nullptr);
SparseMatrix weightedBarycentricMass(const Points& vertices, const Triangles& triangles, const Eigen::VectorXd& weights,
                                     double minimum_face_quality);

}  // namespace humanfit
