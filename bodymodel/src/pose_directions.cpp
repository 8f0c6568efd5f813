#include "humanfit/bodymodel/pose_directions.h"

#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "vector_clones.h"

namespace humanfit {

namespace pose_directions_detail {

constexpr std::size_t kHugePage = std::size_t(2) << 20;

// The alignment of a block of `count` floats (the same in allocate and deallocate).
static std::align_val_t alignmentFor(std::size_t count) {
  return std::align_val_t(count * sizeof(float) >= kHugePage ? kHugePage : 64);
}

void* allocateFloats(std::size_t count) {
  const std::align_val_t alignment = alignmentFor(count);
  void* pointer = ::operator new(count * sizeof(float), alignment);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (static_cast<std::size_t>(alignment) == kHugePage) {
    // A hint: without transparent huge pages the call fails and nothing changes.
    madvise(pointer, (count * sizeof(float)) / kHugePage * kHugePage, MADV_HUGEPAGE);
  }
#endif
  return pointer;
}

void deallocateFloats(void* pointer, std::size_t count) { ::operator delete(pointer, alignmentFor(count)); }

}  // namespace pose_directions_detail

void PoseDirections::resize(Eigen::Index rows, Eigen::Index columns) {
  rows_ = rows;
  columns_ = columns;
  values_.assign(static_cast<std::size_t>(numTiles() * columns_ * kTileRows), 0.0f);
}

Eigen::MatrixXf PoseDirections::toMatrix() const {
  Eigen::MatrixXf matrix(rows_, columns_);
  for (Eigen::Index c = 0; c < columns_; ++c) {
    for (Eigen::Index r = 0; r < rows_; ++r) matrix(r, c) = (*this)(r, c);
  }
  return matrix;
}

// The forward pass's dominant cost: 3#V x 9(#J-1) products (4.3 million for SMPL),
// memory-bound. The lane loop has no dependence between iterations, so the compiler turns
// it into SIMD (float loads widened to double, one multiply-add per lane) without
// reordering any row's sum (no -ffast-math needed).
HUMANFIT_VECTOR_CLONES
static void addTiledProduct(const float* values, Eigen::Index rows, Eigen::Index columns, const double* x,
                            double* out) {
  constexpr Eigen::Index kTile = PoseDirections::kTileRows;
  for (Eigen::Index first = 0; first < rows; first += kTile) {
    const float* block = values + first * columns;
    double sums[kTile] = {};
    for (Eigen::Index c = 0; c < columns; ++c) {
      const double factor = x[c];
      const float* column = block + c * kTile;
      for (Eigen::Index lane = 0; lane < kTile; ++lane) sums[lane] += static_cast<double>(column[lane]) * factor;
    }
    const Eigen::Index count = std::min(kTile, rows - first);
    for (Eigen::Index lane = 0; lane < count; ++lane) out[first + lane] += sums[lane];
  }
}

void PoseDirections::addProductTo(const double* x, double* out) const {
  addTiledProduct(values_.data(), rows_, columns_, x, out);
}

}  // namespace humanfit
