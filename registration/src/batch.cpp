// The batch runner: a pool of threads claiming items in order from a shared counter, each
// item's outcome recorded in its own slot, so results keep the items' order whatever order
// the threads finish in.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <set>
#include <system_error>
#include <thread>

#include "humanfit/core/error.h"
#include "humanfit/registration/batch.h"

namespace humanfit {
namespace {

const std::set<std::string>& fixedColumns() {
  static const std::set<std::string> columns = {"index", "line", "scan", "output_dir", "status", "seconds", "message"};
  return columns;
}

// Empty when the fields are usable as CSV columns, else why not.
std::string fieldProblem(const BatchFields& fields) {
  std::set<std::string> keys;
  for (const auto& [key, value] : fields) {
    if (fixedColumns().count(key)) {
      return "the job returned a field named '" + key + "', which is a fixed summary column; rename it";
    }
    if (!keys.insert(key).second) return "the job returned the field '" + key + "' twice";
  }
  return "";
}

std::string currentExceptionMessage() {
  try {
    throw;
  } catch (const std::exception& error) {
    return error.what();
  } catch (...) {
    return "unknown exception";
  }
}

BatchItemResult processItem(const BatchItem& item, const BatchJob& job, const CompletionCheck& is_complete) {
  BatchItemResult result;
  result.item = item;
  try {
    if (is_complete && is_complete(item)) {
      result.status = BatchStatus::Skipped;
      return result;
    }
  } catch (...) {
    result.status = BatchStatus::Failed;
    result.message = "completion check failed: " + currentExceptionMessage();
    return result;
  }
  const auto start = std::chrono::steady_clock::now();
  try {
    BatchFields fields = job(item);
    const std::string problem = fieldProblem(fields);
    if (problem.empty()) {
      result.status = BatchStatus::Registered;
      result.fields = std::move(fields);
    } else {
      result.status = BatchStatus::Failed;
      result.message = problem;
    }
  } catch (...) {
    result.status = BatchStatus::Failed;
    result.message = currentExceptionMessage();
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace

std::string batchStatusName(BatchStatus status) {
  switch (status) {
    case BatchStatus::Registered:
      return "registered";
    case BatchStatus::Skipped:
      return "skipped";
    case BatchStatus::Failed:
      return "failed";
  }
  throw Error("unknown batch status " + std::to_string(static_cast<int>(status)));
}

BatchSummary runBatch(const std::vector<BatchItem>& items, const BatchJob& job, const CompletionCheck& is_complete,
                      const BatchOptions& options, const BatchItemCallback& on_item_done) {
  if (options.jobs < 1) {
    throw Error("batch: the number of parallel jobs must be at least 1, got " + std::to_string(options.jobs));
  }
  if (!job) throw Error("batch: no job function given");

  const int total = static_cast<int>(items.size());
  BatchSummary summary;
  summary.results.resize(items.size());
  std::atomic<int> next{0};
  std::atomic<bool> stop{false};
  std::mutex done_mutex;  // guards done, callback_error and the callback calls
  int done = 0;
  std::exception_ptr callback_error;

  auto work = [&]() {
    while (!stop.load()) {
      const int position = next.fetch_add(1);
      if (position >= total) return;
      BatchItemResult result = processItem(items[position], job, is_complete);
      std::lock_guard<std::mutex> lock(done_mutex);
      summary.results[position] = std::move(result);
      ++done;
      if (on_item_done && !callback_error) {
        try {
          on_item_done(summary.results[position], done, total);
        } catch (...) {
          callback_error = std::current_exception();
          stop.store(true);
        }
      }
    }
  };

  const int num_threads = std::max(1, std::min(options.jobs, total));
  std::vector<std::thread> threads;
  threads.reserve(num_threads - 1);
  try {
    for (int t = 1; t < num_threads; ++t) threads.emplace_back(work);
  } catch (const std::system_error& error) {
    stop.store(true);
    for (std::thread& thread : threads) thread.join();
    throw Error("batch: cannot start " + std::to_string(num_threads) + " worker threads (" + error.what() +
                "); use fewer parallel jobs");
  }
  work();
  for (std::thread& thread : threads) thread.join();
  if (callback_error) std::rethrow_exception(callback_error);

  for (const BatchItemResult& result : summary.results) {
    if (result.status == BatchStatus::Registered) ++summary.registered;
    if (result.status == BatchStatus::Skipped) ++summary.skipped;
    if (result.status == BatchStatus::Failed) ++summary.failed;
  }
  return summary;
}

}  // namespace humanfit
