#pragma once
// Internal: the per-vertex loops of the forward pass (forward.h), not part of humanfit's
// API (docs/library.md).

#include <Eigen/Core>
#include <algorithm>

#include "humanfit/bodymodel/body_model.h"

namespace humanfit {

namespace forward_detail {

// The two per-vertex loops of the forward pass, generic over the scalar. For double they
// are also compiled, from this same code, with SIMD instruction sets picked at load time
// (forward.cpp); the non-template overloads below are those.

// out += D x for a 3#V by n matrix D (column-major) and n = count coefficients x. Two
// columns per pass over out, so half the passes (docs/performance.md).
template <typename T>
void addLinearCombination(const Eigen::MatrixXd& directions, const T* coefficients, int count, T* out) {
  const Eigen::Index rows = directions.rows();
  int k = 0;
  for (; k + 1 < count; k += 2) {
    const double* first = directions.col(k).data();
    const double* second = directions.col(k + 1).data();
    const T& a = coefficients[k];
    const T& b = coefficients[k + 1];
    for (Eigen::Index r = 0; r < rows; ++r) out[r] += first[r] * a + second[r] * b;
  }
  if (k < count) {
    const double* column = directions.col(k).data();
    const T& c = coefficients[k];
    for (Eigen::Index r = 0; r < rows; ++r) out[r] += column[r] * c;
  }
}
void addLinearCombination(const Eigen::MatrixXd& directions, const double* coefficients, int count, double* out);

// Linear blend skinning: out_i = scale * (V_p,i + sum_k W_ik D_k [V_p,i; 1]) + translation,
// with D_k = A_k - [I | 0] (row-major 3x4, 12 values per joint). Equal to
// scale * sum_k W_ik A_k [V_p,i; 1] + translation since the weights sum to one, and exact
// in the rest pose (D_k = 0). rest and out are #V x 3 row-major.
// One vertex of skinVertices: out = scale * (point + B [point; 1]) + translation for its
// blended displacement B = sum_k W_ik D_k (row-major 3x4).
template <typename T>
void skinPoint(const T* blended, const T* point, const T& scale, const T* translation, T* out) {
  for (int r = 0; r < 3; ++r) {
    const T* row = blended + 4 * r;
    const T skinned = point[r] + (row[0] * point[0] + row[1] * point[1] + row[2] * point[2]) + row[3];
    out[r] = scale * skinned + translation[r];
  }
}

template <typename T>
void skinVertices(const SparseMatrixRowMajor& weights, const T* displacements, const T* rest, const T& scale,
                  const T* translation, T* out) {
  for (Eigen::Index i = 0; i < weights.rows(); ++i) {
    T blended[12];
    std::fill(blended, blended + 12, T(0));
    for (SparseMatrixRowMajor::InnerIterator it(weights, i); it; ++it) {
      const T* displacement = displacements + 12 * it.col();
      const double weight = it.value();
      for (int e = 0; e < 12; ++e) blended[e] += weight * displacement[e];
    }
    skinPoint(blended, rest + 3 * i, scale, translation, out + 3 * i);
  }
}
void skinVertices(const SparseMatrixRowMajor& weights, const double* displacements, const double* rest,
                  const double& scale, const double* translation, double* out);

}  // namespace forward_detail

}  // namespace humanfit
