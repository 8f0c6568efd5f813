// The batch runner: a pool of threads claiming items in order from a shared counter, each
// item's outcome recorded in its own slot, so results keep the items' order whatever order
// the threads finish in. Items whose folder another process has locked go to a list of put
// off items, taken up (waiting for their locks) once the counter has run out.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <set>
#include <system_error>
#include <thread>

#include "humanfit/core/atomic_file.h"
#include "humanfit/core/error.h"
#include "humanfit/registration/batch.h"
#include "humanfit/registration/batch_lock.h"

namespace humanfit {
namespace {

// Empty when the fields are usable as CSV columns, else why not.
std::string fieldProblem(const BatchFields& fields) {
  const std::vector<std::string>& fixed = batchSummaryFixedColumns();
  std::set<std::string> keys;
  for (const auto& [key, value] : fields) {
    if (std::find(fixed.begin(), fixed.end(), key) != fixed.end()) {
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

// Registered with `fields`, or failed when they are unusable.
void takeFields(BatchItemResult& result, BatchFields fields) {
  const std::string problem = fieldProblem(fields);
  if (problem.empty()) {
    result.status = BatchStatus::Registered;
    result.fields = std::move(fields);
  } else {
    result.status = BatchStatus::Failed;
    result.message = problem;
  }
}

BatchItemResult processItem(const BatchItem& item, const BatchJob& job, const CompletionCheck& is_complete) {
  BatchItemResult result;
  result.item = item;
  try {
    if (is_complete) {
      if (std::optional<BatchRecord> record = is_complete(item)) {
        takeFields(result, std::move(record->fields));
        result.resumed = result.status == BatchStatus::Registered;
        if (result.resumed) result.seconds = record->seconds;
        return result;
      }
    }
  } catch (...) {
    result.status = BatchStatus::Failed;
    result.message = "completion check failed: " + currentExceptionMessage();
    return result;
  }
  const auto start = std::chrono::steady_clock::now();
  try {
    takeFields(result, job(item));
  } catch (...) {
    result.status = BatchStatus::Failed;
    result.message = currentExceptionMessage();
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

BatchItemResult failedItem(const BatchItem& item, const std::string& message) {
  BatchItemResult result;
  result.item = item;
  result.status = BatchStatus::Failed;
  result.message = message;
  return result;
}

// The item processed under its folder lock, already taken, with stale temporaries removed.
BatchItemResult processLockedItem(const BatchItem& item, const BatchJob& job, const CompletionCheck& is_complete) {
  try {
    removeAtomicWriteLeftovers(item.output_dir);
  } catch (...) {
    return failedItem(item, currentExceptionMessage());
  }
  return processItem(item, job, is_complete);
}

}  // namespace

const std::vector<std::string>& batchSummaryFixedColumns() {
  static const std::vector<std::string> columns = {"index",  "line",    "scan",    "output_dir",
                                                   "status", "seconds", "message", "resumed"};
  return columns;
}

std::string batchStatusName(BatchStatus status) {
  switch (status) {
    case BatchStatus::Registered:
      return "registered";
    case BatchStatus::Failed:
      return "failed";
  }
  throw Error("unknown batch status " + std::to_string(static_cast<int>(status)));
}

BatchSummary runBatch(const std::vector<BatchItem>& items, const BatchJob& job, const CompletionCheck& is_complete,
                      const BatchOptions& options, const BatchItemCallback& on_item_done) {
  validateBatchOptions(options);
  if (!job) throw Error("batch: no job function given");

  const int total = static_cast<int>(items.size());
  BatchSummary summary;
  summary.results.resize(items.size());
  std::atomic<int> next{0};
  std::atomic<bool> stop{false};
  std::mutex done_mutex;  // guards done, put_off, callback_error and the callback calls
  int done = 0;
  std::deque<int> put_off;  // positions whose folder lock someone else held
  std::exception_ptr callback_error;

  // Runs a callback under done_mutex (held by the caller); its exception stops the batch.
  const auto call = [&](const auto& callback) {
    if (callback_error) return;
    try {
      callback();
    } catch (...) {
      callback_error = std::current_exception();
      stop.store(true);
    }
  };
  const auto finish = [&](int position, BatchItemResult result) {
    std::lock_guard<std::mutex> lock(done_mutex);
    summary.results[position] = std::move(result);
    ++done;
    if (on_item_done) call([&] { on_item_done(summary.results[position], done, total); });
  };
  // The item's lock without waiting, or nothing (the item is then put off, or failed).
  const auto tryLock = [&](int position) -> std::optional<FolderLock> {
    const BatchItem& item = items[position];
    try {
      if (std::optional<FolderLock> lock = FolderLock::tryAcquire(item.output_dir)) return lock;
    } catch (...) {
      finish(position, failedItem(item, currentExceptionMessage()));
      return std::nullopt;
    }
    std::lock_guard<std::mutex> lock(done_mutex);
    put_off.push_back(position);
    if (options.on_wait) call([&] { options.on_wait(item, folderLockHolder(item.output_dir)); });
    return std::nullopt;
  };
  // A put-off item, once its lock is free.
  const auto processPutOff = [&](int position) {
    const BatchItem& item = items[position];
    const std::string holder = folderLockHolder(item.output_dir);
    BatchItemResult result;
    try {
      const FolderLock lock = FolderLock::acquire(item.output_dir);
      result = processLockedItem(item, job, is_complete);
    } catch (...) {
      result = failedItem(item, currentExceptionMessage());
    }
    if (result.resumed) result.message = "completed by " + holder + " while this run waited";
    finish(position, std::move(result));
  };

  auto work = [&]() {
    while (!stop.load()) {
      const int position = next.fetch_add(1);
      if (position >= total) break;
      if (!options.lock_output_dirs) {
        finish(position, processItem(items[position], job, is_complete));
        continue;
      }
      if (const std::optional<FolderLock> lock = tryLock(position)) {
        finish(position, processLockedItem(items[position], job, is_complete));
      }
    }
    while (!stop.load()) {
      int position = 0;
      {
        std::lock_guard<std::mutex> lock(done_mutex);
        if (put_off.empty()) return;
        position = put_off.front();
        put_off.pop_front();
      }
      processPutOff(position);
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
    if (result.status == BatchStatus::Registered) ++(result.resumed ? summary.resumed : summary.registered);
    if (result.status == BatchStatus::Failed) ++summary.failed;
  }
  return summary;
}

}  // namespace humanfit
