#pragma once
// The cotangent Laplacian and the mass matrices of a triangle mesh (the linear finite-element
// discretisation of the Laplace-Beltrami operator; Pinkall and Polthier 1993, Meyer et al.
// 2003, "Discrete Differential-Geometry Operators for Triangulated 2-Manifolds").
//
// Sign convention: L is positive semi-definite (the stiffness matrix), so the eigenproblem
// L phi = lambda M phi has lambda >= 0.
//
// What is done with what real scans contain:
//   boundaries           nothing special: the finite-element form gives natural (Neumann)
//                        boundary conditions.
//   several components   nothing special: L is block diagonal up to ordering, each
//                        component adds one zero eigenvalue (eigenpairs.h shifts below 0).
//   degenerate triangles faces whose quality 4 sqrt(3) area / (sum of squared edge lengths)
//                        is below LaplacianOptions::minimum_face_quality (zero-area and
//                        collinear faces, repeated corners) are left out of L and M, and
//                        counted in LaplacianSummary::skipped_faces.
//   needle triangles     kept, with exact cotangents computed as dot / (2 area) (never via
//                        acos/tan); each face's 3x3 stiffness block is positive semi-definite
//                        whatever its angles, so L stays PSD and symmetric. Cotangents are
//                        NOT clamped (clamping breaks per-face PSD); optional clamping of
//                        negative edge weights is available for callers that need an
//                        M-matrix (LaplacianOptions::clamp_negative_weights).
//   duplicate vertices   not merged here: an unwelded seam acts as a boundary. Call
//                        weldDuplicateVertices (weld_vertices.h) first to merge them.
//   non-manifold edges   the sum over every face incident to the edge (the "tufted"
//                        behaviour of summing face blocks; no intrinsic Delaunay flips):
//                        still symmetric PSD, eigenpairs are well defined.
//   unreferenced vertices get an empty row in L and zero mass; the eigensolver refuses them
//                        with the vertex index (see eigenpairs.h).

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "humanfit/core/mesh.h"

namespace humanfit {

using SparseMatrix = Eigen::SparseMatrix<double>;  // column-major, int indices

struct LaplacianOptions {
  // Faces with quality below this (1 = equilateral, 0 = degenerate) are skipped. The default
  // removes only numerically degenerate faces (a needle of aspect ratio 1e6 is still kept).
  double minimum_face_quality = 1e-12;
  // Set negative off-diagonal weights (from obtuse angles) to zero. Off by default: the
  // result is no longer the finite-element operator and converges to the wrong spectrum.
  bool clamp_negative_weights = false;
};

// Checks minimum_face_quality in [0, 1]; throws humanfit::Error naming the field.
// cotangentLaplacian and massMatrix call it.
void validateLaplacianOptions(const LaplacianOptions& options);

struct LaplacianSummary {
  int skipped_faces = 0;          // faces below minimum_face_quality
  int negative_weight_edges = 0;  // edges whose summed cotangent weight is negative
  int clamped_edges = 0;          // of those, clamped to zero (clamp_negative_weights)
};

// Cotangent Laplacian, L_ij = -(cot a_ij + cot b_ij) / 2 summed over the faces containing
// edge ij, L_ii = -sum_j L_ij.
// Inputs:
//   mesh     vertices #V by 3, faces #F by 3 (indices in [0, #V))
//   options  see LaplacianOptions
// Outputs:
//   summary  (optional) what was skipped or clamped
// Returns #V by #V symmetric positive semi-definite sparse matrix.
// Throws humanfit::Error on a face index out of range or a non-finite vertex (named).
SparseMatrix cotangentLaplacian(const TriangleMesh& mesh, const LaplacianOptions& options = {},
                                LaplacianSummary* summary = nullptr);

enum class MassType {
  Barycentric,  // lumped: a third of each incident face's area (diagonal)
  Voronoi,      // lumped: mixed Voronoi areas of Meyer et al. 2003, fig. 4 (diagonal)
  Full,         // consistent finite-element mass: area/12 * [2 1 1; 1 2 1; 1 1 2] per face
};

// Mass matrix #V by #V (diagonal for the lumped types), in square metres; faces skipped by
// the same quality rule as cotangentLaplacian. Row sums equal the vertex areas; the total
// equals the area of the faces kept.
SparseMatrix massMatrix(const TriangleMesh& mesh, MassType type = MassType::Voronoi,
                        const LaplacianOptions& options = {});

// Quality 4 sqrt(3) area / (l0^2 + l1^2 + l2^2) of one triangle (1 equilateral, 0 degenerate).
double triangleQuality(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace humanfit
