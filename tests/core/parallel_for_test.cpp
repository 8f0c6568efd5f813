// parallelFor: every index visited exactly once, the thread cap, short ranges on the
// calling thread, and an exception of a worker's chunk rethrown after every thread joined;
// parallelForClaimingChunks: every index once, in chunks of the size, on numbered threads.
#include "humanfit/core/parallel_for.h"

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "test_support/error_message.h"

namespace humanfit {
namespace {

TEST(ParallelFor, VisitsEveryIndexOnceInContiguousChunks) {
  for (int count : {1, 7, 1000, 12345}) {
    std::vector<std::atomic<int>> visits(count);
    std::mutex mutex;
    std::vector<std::pair<int, int>> chunks;
    parallelFor(count, 16, [&](int begin, int end) {
      for (int i = begin; i < end; ++i) ++visits[i];
      std::lock_guard<std::mutex> lock(mutex);
      chunks.emplace_back(begin, end);
    });
    for (int i = 0; i < count; ++i) ASSERT_EQ(visits[i].load(), 1) << "count " << count << ", index " << i;
    for (const auto& [begin, end] : chunks) EXPECT_LT(begin, end) << "count " << count;
  }
  bool called = false;
  parallelFor(0, 1, [&](int, int) { called = true; });
  EXPECT_FALSE(called);
}

TEST(ParallelFor, RespectsTheThreadCapAndRunsShortRangesOnTheCallingThread) {
  std::mutex mutex;
  std::set<std::thread::id> threads;
  std::vector<std::pair<int, int>> chunks;
  auto record = [&](int begin, int end) {
    std::lock_guard<std::mutex> lock(mutex);
    threads.insert(std::this_thread::get_id());
    chunks.emplace_back(begin, end);
  };
  parallelFor(10000, 1, record, 2);
  EXPECT_LE(threads.size(), 2u);
  EXPECT_LE(chunks.size(), 2u);
  threads.clear();
  chunks.clear();
  // Fewer than 2 * min_chunk indices: one call on this thread.
  parallelFor(19, 10, record);
  ASSERT_EQ(chunks.size(), 1u);
  EXPECT_EQ(chunks[0], std::make_pair(0, 19));
  EXPECT_EQ(*threads.begin(), std::this_thread::get_id());
}

TEST(ParallelFor, RethrowsAWorkersExceptionAfterTheOtherChunksFinish) {
  const int count = 4000;
  std::vector<std::atomic<int>> visits(count);
  // The chunk holding the last index throws: a worker's chunk whenever there are several
  // threads (the calling thread takes the first chunk), the only chunk otherwise.
  const std::string message = testing::errorMessage([&] {
    parallelFor(count, 1, [&](int begin, int end) {
      if (end == count) throw Error("chunk [" + std::to_string(begin) + ", " + std::to_string(end) + ")");
      for (int i = begin; i < end; ++i) ++visits[i];
    });
  });
  EXPECT_EQ(message.rfind("chunk [", 0), 0u) << message;
  EXPECT_NE(message.find(", 4000)"), std::string::npos) << message;
  // Every index before the throwing chunk was visited: its threads were joined first.
  const int thrown_begin = std::stoi(message.substr(7));
  for (int i = 0; i < thrown_begin; ++i) ASSERT_EQ(visits[i].load(), 1) << i;
}

TEST(ParallelForClaimingChunks, VisitsEveryIndexOnceInChunksOfTheSizeOnNumberedThreads) {
  for (int count : {1, 7, 1000, 12345}) {
    std::vector<std::atomic<int>> visits(count);
    std::mutex mutex;
    std::vector<std::pair<int, int>> chunks;
    std::set<int> thread_numbers;
    parallelForClaimingChunks(
        count, 16,
        [&](int thread, int begin, int end) {
          for (int i = begin; i < end; ++i) ++visits[i];
          std::lock_guard<std::mutex> lock(mutex);
          chunks.emplace_back(begin, end);
          thread_numbers.insert(thread);
        },
        2);
    for (int i = 0; i < count; ++i) ASSERT_EQ(visits[i].load(), 1) << "count " << count << ", index " << i;
    for (const auto& [begin, end] : chunks) {
      EXPECT_EQ(begin % 16, 0) << "count " << count;
      EXPECT_EQ(end - begin, std::min(16, count - begin)) << "count " << count;
    }
    EXPECT_EQ(static_cast<int>(chunks.size()), (count + 15) / 16);
    EXPECT_GE(*thread_numbers.begin(), 0);
    EXPECT_LT(*thread_numbers.rbegin(), 2);
  }
  bool called = false;
  parallelForClaimingChunks(0, 1, [&](int, int, int) { called = true; });
  EXPECT_FALSE(called);
}

TEST(ParallelForClaimingChunks, RethrowsAChunksException) {
  const std::string message = testing::errorMessage([&] {
    parallelForClaimingChunks(100, 10, [&](int, int begin, int) {
      if (begin == 50) throw Error("chunk at 50");
    });
  });
  EXPECT_EQ(message, "chunk at 50");
}

}  // namespace
}  // namespace humanfit
