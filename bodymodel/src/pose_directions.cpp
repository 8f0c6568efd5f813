#include "humanfit/bodymodel/pose_directions.h"

#include <new>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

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

#if defined(__x86_64__) && defined(__GNUC__)
// The same sums for CPUs with AVX2 and FMA but not AVX-512, written out: each group of
// four floats is widened by one load-and-convert (the compiled AVX2 clone loads eight and
// splits them, twice the instructions), and the stream is prefetched kPrefetchAhead floats
// (8 kB) ahead: the hardware prefetcher alone does not keep the stream busy while the core
// converts and multiplies (docs/performance.md). On an AVX-512 machine the compiled
// x86-64-v4 clone runs at the memory's pace, and is used.
static constexpr std::size_t kPrefetchAhead = 2048;
static constexpr std::size_t kFloatsPerCacheLine = 16;  // a tile column (32 floats) spans two

__attribute__((target("avx2,fma"))) static void addTiledProductAvx2(const float* values, Eigen::Index tiles,
                                                                    Eigen::Index columns, Eigen::Index rows,
                                                                    const double* x, double* out) {
  constexpr int kGroups = PoseDirections::kTileRows / 4;
  const std::size_t size = static_cast<std::size_t>(tiles * columns) * PoseDirections::kTileRows;
  std::size_t offset = 0;
  for (Eigen::Index tile = 0; tile < tiles; ++tile) {
    __m256d sums[kGroups];
    for (__m256d& sum : sums) sum = _mm256_setzero_pd();
    for (Eigen::Index c = 0; c < columns; ++c, offset += PoseDirections::kTileRows) {
      if (offset + kPrefetchAhead + kFloatsPerCacheLine < size) {
        const float* ahead = values + offset + kPrefetchAhead;
        _mm_prefetch(reinterpret_cast<const char*>(ahead), _MM_HINT_T0);
        _mm_prefetch(reinterpret_cast<const char*>(ahead + kFloatsPerCacheLine), _MM_HINT_T0);
      }
      const __m256d coefficient = _mm256_broadcast_sd(x + c);
      for (int group = 0; group < kGroups; ++group) {
        const __m256d entries = _mm256_cvtps_pd(_mm_load_ps(values + offset + 4 * group));
        sums[group] = _mm256_fmadd_pd(entries, coefficient, sums[group]);
      }
    }
    double tile_sums[PoseDirections::kTileRows];
    for (int group = 0; group < kGroups; ++group) _mm256_storeu_pd(tile_sums + 4 * group, sums[group]);
    const Eigen::Index first = tile * PoseDirections::kTileRows;
    const Eigen::Index count = std::min(PoseDirections::kTileRows, rows - first);
    for (Eigen::Index lane = 0; lane < count; ++lane) out[first + lane] += tile_sums[lane];
  }
}

static bool useAvx2Kernel() {
  static const bool use =
      __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && !__builtin_cpu_supports("avx512f");
  return use;
}
#endif

void PoseDirections::addProductTo(const double* x, double* out) const {
#if defined(__x86_64__) && defined(__GNUC__)
  if (useAvx2Kernel()) {
    addTiledProductAvx2(values_.data(), numTiles(), columns_, rows_, x, out);
    return;
  }
#endif
  addTiledProduct(*this, x, out);
}

}  // namespace humanfit
