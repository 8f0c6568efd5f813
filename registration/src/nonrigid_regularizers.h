#pragma once
// The regularisers of the non-rigid refinement (nonrigid_refinement.h) in local/global
// form, on the vertex graph of the start mesh:
//   ARAP   sum_i sum_{j in N(i)} ||(x_i - x_j) - R_i (p_i - p_j)||^2 (Sorkine and Alexa
//          2007, eq. 3, uniform weights). Local step: R_i = argmin, the rotation closest to
//          S_i = sum_j (p_i - p_j)(x_i - x_j)^T (SVD, reflection removed, their eq. 6).
//          Global step: the normal equations have the matrix 2 L (L = D - W, the graph
//          Laplacian) and the right-hand side b_i = sum_j (R_i + R_j)(p_i - p_j) (their eq. 9).
//   edge   sum_e (|x_i - x_j| - l_e)^2 = min over unit u_e of ||(x_i - x_j) - l_e u_e||^2
//          (Liu et al. 2013): local step u_e = (x_i - x_j)/|x_i - x_j|, global matrix L,
//          right-hand side b_i = sum_j l_ij u_ij.
//   Laplacian of the displacements d = x - p: sum_i ||(U d)_i||^2 with the umbrella
//          operator (U d)_i = d_i - mean_{j in N(i)} d_j; quadratic, matrix U^T U,
//          right-hand side U^T U p.
// All quantities are per coordinate: the three coordinates share every matrix.
#include <Eigen/Core>
#include <Eigen/Sparse>
#include <array>
#include <functional>
#include <vector>

#include "humanfit/core/mesh.h"

namespace humanfit::nonrigid {

using SparseMatrix = Eigen::SparseMatrix<double>;

// The vertex graph of a triangle mesh and its rest shape.
struct MeshGraph {
  int num_vertices = 0;
  Points rest;                                             // p, #V by 3
  std::vector<std::array<int, 2>> edges;                   // unique undirected edges, first < second
  std::vector<double> rest_lengths;                        // per edge, |p_i - p_j|
  std::vector<std::vector<int>> neighbors;                 // one-ring per vertex, ascending
  std::vector<std::vector<double>> neighbor_rest_lengths;  // |p_i - p_j| per neighbour
  SparseMatrix laplacian;                                  // L = D - W, #V by #V
  SparseMatrix umbrella_gram;                              // U^T U, #V by #V
  int numHalfEdges() const { return 2 * static_cast<int>(edges.size()); }
};

// Builds the graph of `mesh` (faces with valid indices), rest shape = its vertices.
MeshGraph buildMeshGraph(const TriangleMesh& mesh);

// parallelFor (core/parallel_for.h) on up to num_threads threads, chunks of >= 256.
void runParallel(int num_threads, int count, const std::function<void(int, int)>& body);

// ARAP local step: the rotation of every vertex for positions x (#V by 3).
void fitRotations(const MeshGraph& graph, const Points& x, std::vector<Eigen::Matrix3d>& rotations, int num_threads);

// ARAP global right-hand side b (#V by 3, overwritten): b_i = sum_j (R_i + R_j)(p_i - p_j).
void arapRightHandSide(const MeshGraph& graph, const std::vector<Eigen::Matrix3d>& rotations, Points& b,
                       int num_threads);

// Edge-length right-hand side for positions x (local step included), overwritten:
// b_i = sum_j l_ij (x_i - x_j)/|x_i - x_j| (the rest direction where x_i = x_j).
void edgeRightHandSide(const MeshGraph& graph, const Points& x, Points& b, int num_threads);

// The unnormalised energies (sums as in the header comment).
double arapEnergy(const MeshGraph& graph, const Points& x, const std::vector<Eigen::Matrix3d>& rotations);
double edgeEnergy(const MeshGraph& graph, const Points& x);
double laplacianEnergy(const MeshGraph& graph, const Points& x);

}  // namespace humanfit::nonrigid
