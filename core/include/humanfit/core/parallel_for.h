#pragma once
// Splits an index range over threads: the one parallel loop of humanfit (k-d tree batch
// queries, closest points, the MakeHuman converter), and its variant for items of uneven cost
// (normal estimation, the coarse fits of the registration's starts).

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "humanfit/core/available_cores.h"

namespace humanfit {

// Calls body(begin, end) on contiguous chunks covering [0, count), one chunk per thread,
// on up to availableCores() threads (and at most max_threads when it is positive). Ranges
// shorter than 2 * min_chunk run on the calling thread. body must be safe to call concurrently on
// disjoint ranges. The first exception thrown by any chunk is rethrown here after all
// threads have joined.
template <typename Body>
void parallelFor(int count, int min_chunk, const Body& body, int max_threads = 0) {
  if (count <= 0) return;
  int hardware = availableCores();
  if (max_threads > 0) hardware = std::min(hardware, max_threads);
  const int num_threads = std::min(hardware, std::max(1, count / std::max(1, min_chunk)));
  if (num_threads <= 1) {
    body(0, count);
    return;
  }
  std::exception_ptr first_error;
  std::mutex error_mutex;
  auto run = [&](int begin, int end) {
    try {
      body(begin, end);
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!first_error) first_error = std::current_exception();
    }
  };
  std::vector<std::thread> threads;
  threads.reserve(num_threads - 1);
  const int chunk = (count + num_threads - 1) / num_threads;
  for (int t = 1; t < num_threads; ++t) {
    const int begin = std::min(count, t * chunk);
    const int end = std::min(count, begin + chunk);
    if (begin < end) threads.emplace_back(run, begin, end);
  }
  run(0, std::min(count, chunk));
  for (std::thread& thread : threads) thread.join();
  if (first_error) std::rethrow_exception(first_error);
}

// Calls body(thread, begin, end) on chunks of `chunk` indices covering [0, count), on up to
// num_threads threads (0: every core availableCores() counts), each
// thread claiming the next chunk when it is done with its last: no thread waits while
// another works through a share of slow items. thread, in [0, num_threads or the core
// count), names the thread's own buffers; 0 is the calling thread. Exceptions as parallelFor's.
template <typename Body>
void parallelForClaimingChunks(int count, int chunk, const Body& body, int num_threads = 0) {
  if (count <= 0) return;
  chunk = std::max(1, chunk);
  const int threads = std::min(num_threads > 0 ? num_threads : availableCores(), (count + chunk - 1) / chunk);
  std::atomic<int> next_chunk{0};
  // One parallelFor index per thread.
  parallelFor(
      threads, 1,
      [&](int first_thread, int end_thread) {
        for (int thread = first_thread; thread < end_thread; ++thread) {
          for (;;) {
            const long long begin = static_cast<long long>(chunk) * next_chunk.fetch_add(1, std::memory_order_relaxed);
            if (begin >= count) break;
            body(thread, static_cast<int>(begin), static_cast<int>(std::min<long long>(count, begin + chunk)));
          }
        }
      },
      threads);
}

}  // namespace humanfit
