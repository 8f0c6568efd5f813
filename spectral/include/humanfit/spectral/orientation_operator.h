#pragma once
// Orientation-aware operators for functional maps (Ren, Poulenard, Wonka and Ovsjanikov
// 2018, "Continuous and Orientation-preserving Correspondences via Functional Maps",
// sec. 4.2). For a descriptor f, the operator
//   g -> <n x grad f, grad g>
// differentiates g along the gradient of f turned by +90 degrees about the outward normal n.
// An orientation-preserving isometry commutes with it; a mirror map flips its sign. So the
// functional map energy's term ||C O_t - O_s C||^2 (functional_map.h) tells a map from its
// mirror image, which descriptors alone cannot.
//
// In a basis Phi (M-orthonormal, #V by k), O_f is the k by k matrix
//   (O_f)_ij = integral of phi_i <n x grad f, grad phi_j> dA,
// computed per triangle with the piecewise-linear gradients of f and phi_j and the mean of
// phi_i over the triangle's corners.

#include <Eigen/Core>
#include <vector>

#include "humanfit/core/mesh.h"
#include "humanfit/spectral/eigenpairs.h"

namespace humanfit {

class SpectralShape;

// The triangles an orientation operator integrates over, each with the gradients of its
// three hat functions and the side its outward normal points to.
class TriangleGradients {
 public:
  // Inputs:
  //   vertices      #V by 3
  //   faces         #F by 3 vertex indices in any winding (a mesh's faces, or a point
  //                 cloud's local triangles)
  //   face_weights  #F weights of each triangle's area (1 for a mesh)
  //   normals       #V outward unit normals; each triangle's normal is turned to their side
  // Triangles of no area are skipped. Throws humanfit::Error on mismatched sizes or a
  // face index out of range.
  TriangleGradients(const Points& vertices, const Triangles& faces, const Eigen::VectorXd& face_weights,
                    const Points& normals);

  int numVertices() const { return num_vertices_; }
  int numTriangles() const { return static_cast<int>(corners_.rows()); }

  // O_f in the basis `eigenvectors` (#V by k) for one function f (#V).
  Eigen::MatrixXd orientationOperator(const Eigen::MatrixXd& eigenvectors, const Eigen::VectorXd& function) const;
  // One O_f per column of `functions` (#V by d).
  std::vector<Eigen::MatrixXd> orientationOperators(const Eigen::MatrixXd& eigenvectors,
                                                    const Eigen::MatrixXd& functions) const;

 private:
  int num_vertices_ = 0;
  Triangles corners_;          // kept triangles
  Points normals_;             // their outward unit normals
  Eigen::VectorXd areas_;      // their weighted areas
  Eigen::MatrixXd gradients_;  // #kept by 9: the hat gradients of corners 0, 1, 2 (x, y, z each)
};

// The triangles of a SpectralShape: a mesh's faces (weight 1), or a point cloud's local
// triangles with their weights (point_cloud_laplacian.h). `normals` are #V outward unit
// normals (the scan's estimated normals, or vertexNormals of a consistently wound mesh).
TriangleGradients triangleGradients(SpectralShape& shape, const Points& normals);

// A shape's outward unit normals as the orientation term takes them: a mesh's or a cloud's
// own normals when it has them, else (a mesh) the area-weighted normals of its faces, which
// point outward when the faces are wound counter-clockwise seen from outside. Throws
// humanfit::Error for a point cloud without normals (a cloud's sides are not known).
Points outwardNormals(const SpectralShape& shape);

// One operator per column of `functions` (#V by d), each column first scaled to unit
// M-norm, as the functional map's descriptors are.
std::vector<Eigen::MatrixXd> orientationOperators(const TriangleGradients& triangles,
                                                  const Eigen::MatrixXd& eigenvectors, const SparseMatrix& mass,
                                                  const Eigen::MatrixXd& functions);

}  // namespace humanfit
