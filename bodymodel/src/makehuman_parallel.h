#pragma once
// Private to humanfit_bodymodel: runs body(begin, end) over contiguous chunks of
// [0, count) on up to two threads (the converter runs at build time on a shared 2-core
// machine). body must be safe to call concurrently on disjoint ranges; the first exception
// of any chunk is rethrown after both threads have joined.

#include <algorithm>
#include <exception>
#include <thread>

namespace humanfit {
namespace makehuman {

template <typename Body>
void parallelChunks(int count, const Body& body) {
  if (count <= 0) return;
  const int hardware = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  if (count < 2 || hardware < 2) {
    body(0, count);
    return;
  }
  const int middle = count / 2;
  std::exception_ptr second_error;
  std::thread second([&] {
    try {
      body(middle, count);
    } catch (...) {
      second_error = std::current_exception();
    }
  });
  std::exception_ptr first_error;
  try {
    body(0, middle);
  } catch (...) {
    first_error = std::current_exception();
  }
  second.join();
  if (first_error) std::rethrow_exception(first_error);
  if (second_error) std::rethrow_exception(second_error);
}

}  // namespace makehuman
}  // namespace humanfit
