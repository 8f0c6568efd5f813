#pragma once
// Internal: the storage of PoseDirections (pose_directions.h), not part of humanfit's API
// (docs/library.md).
#include <cstddef>

namespace humanfit {

namespace pose_directions_detail {
// Storage aligned to cache lines, so every tile column starts on a line of its own; an
// array of 2 MB or more is aligned to 2 MB and, on Linux, advised to use transparent huge
// pages (streaming 17 MB through 4 kB pages costs TLB misses; docs/performance.md).
void* allocateFloats(std::size_t count);
void deallocateFloats(void* pointer, std::size_t count);

template <typename T>
struct CacheLineAllocator {
  static_assert(sizeof(T) == sizeof(float), "pose directions are stored as float");
  using value_type = T;
  CacheLineAllocator() = default;
  template <typename U>
  CacheLineAllocator(const CacheLineAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(allocateFloats(n)); }
  void deallocate(T* p, std::size_t n) { deallocateFloats(p, n); }
  friend bool operator==(const CacheLineAllocator&, const CacheLineAllocator&) { return true; }
  friend bool operator!=(const CacheLineAllocator&, const CacheLineAllocator&) { return false; }
};
}  // namespace pose_directions_detail

}  // namespace humanfit
