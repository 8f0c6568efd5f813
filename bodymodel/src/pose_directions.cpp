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
// memory-bound. The generic product's lane loop has no dependence between iterations, so
// the compiler turns it into SIMD (float loads widened to double, one multiply-add per
// lane) without reordering any row's sum (no -ffast-math needed); this clone compiles it
// with the widest instruction set the CPU has.
HUMANFIT_VECTOR_CLONES
static void addTiledProduct(const PoseDirections& directions, const double* x, double* out) {
  directions.addProductTo<double>(x, out);
}

void PoseDirections::addProductTo(const double* x, double* out) const { addTiledProduct(*this, x, out); }

}  // namespace humanfit
