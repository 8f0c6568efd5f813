#pragma once
// The pose blend shapes P (3#V x 9(#J-1)), the largest array of a body model (4.3 million
// numbers for SMPL), held in single precision and in tiles of kTileRows rows: tile t stores
// rows [kTileRows t, kTileRows (t+1)) column after column. The forward pass computes
// P f for every row; with this layout it reads the array once, front to back, and keeps
// one independent accumulator per row of a tile in SIMD registers, with no horizontal sums
// (docs/performance.md; pose_directions.cpp has the AVX2 kernel).
//
// Single precision halves the dominant memory traffic. SMPL-family files mostly ship
// posedirs as float32 anyway; a float64 file is rounded to 7 significant digits (well
// under a nanometre for centimetre-sized correctives). The products are summed in double.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

#include "humanfit/bodymodel/internal/cache_line_allocator.h"

namespace humanfit {

class PoseDirections {
 public:
  static constexpr Eigen::Index kTileRows = 32;

  PoseDirections() = default;
  // rows x columns, all zero.
  PoseDirections(Eigen::Index rows, Eigen::Index columns) { resize(rows, columns); }
  // From a dense matrix of any storage order and scalar (rounded to float).
  template <typename Derived>
  explicit PoseDirections(const Eigen::MatrixBase<Derived>& matrix) {
    resize(matrix.rows(), matrix.cols());
    for (Eigen::Index c = 0; c < columns_; ++c) {
      for (Eigen::Index r = 0; r < rows_; ++r) (*this)(r, c) = static_cast<float>(matrix(r, c));
    }
  }

  // Discards the contents; the new matrix is all zero.
  void resize(Eigen::Index rows, Eigen::Index columns);

  Eigen::Index rows() const { return rows_; }
  Eigen::Index cols() const { return columns_; }
  float operator()(Eigen::Index row, Eigen::Index column) const { return values_[index(row, column)]; }
  float& operator()(Eigen::Index row, Eigen::Index column) { return values_[index(row, column)]; }
  Eigen::MatrixXf toMatrix() const;

  bool operator==(const PoseDirections& other) const {
    return rows_ == other.rows_ && columns_ == other.columns_ && values_ == other.values_;
  }
  bool operator!=(const PoseDirections& other) const { return !(*this == other); }

  // out[r] += sum_c P(r, c) x[c] for every row r, summed in double. The generic version
  // serves Jets; the double overload runs the same code compiled for SIMD instruction sets
  // picked at load time (pose_directions.cpp).
  void addProductTo(const double* x, double* out) const;
  template <typename T>
  void addProductTo(const T* x, T* out) const;

 private:
  Eigen::Index numTiles() const { return (rows_ + kTileRows - 1) / kTileRows; }
  std::size_t index(Eigen::Index row, Eigen::Index column) const {
    return static_cast<std::size_t>(((row / kTileRows) * columns_ + column) * kTileRows + row % kTileRows);
  }

  Eigen::Index rows_ = 0;
  Eigen::Index columns_ = 0;
  // numTiles() * columns_ * kTileRows values; the rows past rows_ in the last tile are zero.
  std::vector<float, pose_directions_detail::CacheLineAllocator<float>> values_;
};

template <typename T>
void PoseDirections::addProductTo(const T* x, T* out) const {
  std::array<T, kTileRows> sums;
  for (Eigen::Index tile = 0; tile < numTiles(); ++tile) {
    const float* block = values_.data() + static_cast<std::size_t>(tile * columns_ * kTileRows);
    sums.fill(T(0));
    for (Eigen::Index c = 0; c < columns_; ++c) {
      for (Eigen::Index lane = 0; lane < kTileRows; ++lane)
        sums[lane] += static_cast<double>(block[c * kTileRows + lane]) * x[c];
    }
    const Eigen::Index first = tile * kTileRows;
    const Eigen::Index count = std::min(kTileRows, rows_ - first);
    for (Eigen::Index lane = 0; lane < count; ++lane) out[first + lane] += sums[lane];
  }
}

}  // namespace humanfit
