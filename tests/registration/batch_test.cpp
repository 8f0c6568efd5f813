// The batch runner with fake jobs: manifest parsing, shards, failures, resume, parallelism,
// the summary CSV and the progress callback.

#include "humanfit/registration/batch.h"

#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

#include "humanfit/core/error.h"
#include "humanfit/registration/batch_lock.h"
#include "test_support/error_message.h"
#include "test_support/file_contents.h"
#include "test_support/temporary_directory.h"

namespace humanfit {
namespace {

using ::testing::ElementsAre;
using testing::errorMessage;
using ::testing::HasSubstr;
using testing::readFileBytes;
using testing::TemporaryDirectory;
using testing::writeFileBytes;
namespace fs = std::filesystem;

std::string under(const TemporaryDirectory& folder, const std::string& relative) {
  return (folder.path() / relative).lexically_normal().string();
}

// Items named scan0.ply, scan1.ply, ... with outputs under `root`.
std::vector<BatchItem> fakeItems(int count, const std::string& root = "out") {
  std::vector<BatchItem> items;
  for (int i = 0; i < count; ++i) {
    const std::string stem = "scan" + std::to_string(i);
    items.push_back({i, i + 1, stem + ".ply", (fs::path(root) / stem).string()});
  }
  return items;
}

BatchOptions batchOptions(int jobs, bool lock_output_dirs = false) {
  BatchOptions options;
  options.jobs = jobs;
  options.lock_output_dirs = lock_output_dirs;
  return options;
}

std::vector<BatchStatus> statuses(const BatchSummary& summary) {
  std::vector<BatchStatus> result;
  for (const BatchItemResult& item : summary.results) result.push_back(item.status);
  return result;
}

TEST(BatchManifest, SkipsBlankAndCommentLinesTrimsAndResolvesAgainstTheManifestFolder) {
  TemporaryDirectory folder;
  fs::create_directories(folder.path() / "lists");
  const std::string manifest = folder.file("lists/scans.txt");
  writeFileBytes(manifest,
                 "  # scans of the spring session\n"
                 "\n"
                 "scans/alice.ply\n"
                 "\t ../bob.obj  \r\n"
                 "   \n"
                 "/data/carol.xyz\n"
                 "#scans/dave.ply\n"
                 "./eve.off");  // no final newline
  const std::vector<BatchItem> items = readManifest(manifest, "/results");
  ASSERT_EQ(items.size(), 4u);
  const int expected_lines[] = {3, 4, 6, 8};
  const std::string expected_scans[] = {under(folder, "lists/scans/alice.ply"), under(folder, "bob.obj"),
                                        "/data/carol.xyz", under(folder, "lists/eve.off")};
  const std::string expected_outputs[] = {"/results/alice", "/results/bob", "/results/carol", "/results/eve"};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(items[i].index, i);
    EXPECT_EQ(items[i].line, expected_lines[i]);
    EXPECT_EQ(items[i].scan_path, expected_scans[i]);
    EXPECT_EQ(items[i].output_dir, expected_outputs[i]);
  }
}

TEST(BatchManifest, CollidingStemsGetDeterministicSuffixesThatAvoidRealStems) {
  TemporaryDirectory folder;
  const std::string manifest = folder.file("scans.txt");
  writeFileBytes(manifest, "x/a.ply\ny/a.obj\na_2.ply\nz/a.ply\nb.ply\n");
  const std::vector<BatchItem> items = readManifest(manifest, "out");
  std::vector<std::string> outputs;
  for (const BatchItem& item : items) outputs.push_back(item.output_dir);
  // "a_2" is the real stem of line 3, so the second "a" becomes a_3 and the third a_4.
  EXPECT_THAT(outputs, ElementsAre("out/a", "out/a_3", "out/a_2", "out/a_4", "out/b"));
  // The same manifest always gives the same names.
  std::vector<std::string> again;
  for (const BatchItem& item : readManifest(manifest, "out")) again.push_back(item.output_dir);
  EXPECT_EQ(again, outputs);
}

TEST(BatchManifest, RejectsTheSameScanListedTwiceNamingBothLines) {
  TemporaryDirectory folder;
  const std::string manifest = folder.file("scans.txt");
  writeFileBytes(manifest, "# list\nscans/a.ply\nb.ply\n./scans/../scans/a.ply\n");
  EXPECT_EQ(errorMessage([&] { readManifest(manifest, "out"); }),
            "manifest '" + manifest + "' lists the scan '" + under(folder, "scans/a.ply") +
                "' twice, on line 2 and line 4; remove one of them");
}

TEST(BatchManifest, MissingEmptyOrFolderManifestsAndFolderLinesAreErrorsNamingTheFile) {
  TemporaryDirectory folder;
  const std::string missing = folder.file("nothing_here.txt");
  EXPECT_EQ(errorMessage([&] { readManifest(missing, "out"); }),
            "cannot open manifest '" + missing + "' (does the file exist?)");

  const std::string empty = folder.file("empty.txt");
  writeFileBytes(empty, "# only a comment\n\n   \n");
  EXPECT_EQ(
      errorMessage([&] { readManifest(empty, "out"); }),
      "manifest '" + empty + "' lists no scans (every line is blank or a '#' comment); put one scan path per line");

  const std::string zero_bytes = folder.file("zero.txt");
  writeFileBytes(zero_bytes, "");
  EXPECT_THAT(errorMessage([&] { readManifest(zero_bytes, "out"); }), HasSubstr("'" + zero_bytes + "' lists no scans"));

  EXPECT_EQ(errorMessage([&] { readManifest(folder.path().string(), "out"); }),
            "manifest '" + folder.path().string() + "' is a folder, not a text file listing scans");

  const std::string folder_line = folder.file("folder_line.txt");
  writeFileBytes(folder_line, "a.ply\nscans/\n");
  EXPECT_EQ(errorMessage([&] { readManifest(folder_line, "out"); }),
            "manifest '" + folder_line + "' line 2: 'scans/' names a folder, not a scan file");
}

TEST(BatchShard, ParsesZeroBasedIndexOverCount) {
  const Shard first = parseShard("0/1");
  EXPECT_EQ(first.index, 0);
  EXPECT_EQ(first.count, 1);
  const Shard last = parseShard("3/4");
  EXPECT_EQ(last.index, 3);
  EXPECT_EQ(last.count, 4);
  const Shard big = parseShard("17/120");
  EXPECT_EQ(big.index, 17);
  EXPECT_EQ(big.count, 120);
}

TEST(BatchShard, RejectsBadSpecsWithClearMessages) {
  EXPECT_EQ(errorMessage([] { parseShard("3/3"); }),
            "shard '3/3': the shard index must be in 0..2 (shards are 0-based: I/N with 0 <= I < N)");
  EXPECT_EQ(errorMessage([] { parseShard("a/b"); }),
            "shard 'a/b': expected I/N with I and N non-negative whole numbers, e.g. 0/4 for the first of four "
            "shards (0-based)");
  EXPECT_EQ(errorMessage([] { parseShard("-1/2"); }),
            "shard '-1/2': expected I/N with I and N non-negative whole numbers, e.g. 0/4 for the first of four "
            "shards (0-based)");
  EXPECT_EQ(errorMessage([] { parseShard("2"); }),
            "shard '2': expected I/N, e.g. 0/4 for the first of four shards (0-based)");
  EXPECT_EQ(errorMessage([] { parseShard("0/0"); }), "shard '0/0': the shard count must be at least 1");
  for (const char* bad : {"", "/", "1/", "/2", " 0/2", "0/2 ", "+0/2", "0/2/3", "0.5/2", "99999999999/2"}) {
    EXPECT_THAT(errorMessage([&] { parseShard(bad); }), HasSubstr(std::string("shard '") + bad + "'")) << bad;
  }
}

TEST(BatchShard, ShardsCoverEveryItemExactlyOnceForOneToFourMachines) {
  const std::vector<BatchItem> items = fakeItems(11);
  for (int count = 1; count <= 4; ++count) {
    std::vector<int> times_taken(items.size(), 0);
    for (int index = 0; index < count; ++index) {
      const std::vector<BatchItem> shard =
          selectShard(items, parseShard(std::to_string(index) + "/" + std::to_string(count)));
      int previous = -1;
      for (const BatchItem& item : shard) {
        EXPECT_EQ(item.index % count, index);
        EXPECT_GT(item.index, previous);  // manifest order kept
        previous = item.index;
        ++times_taken[item.index];
      }
    }
    EXPECT_EQ(times_taken, std::vector<int>(items.size(), 1)) << count << " shards";
  }
  // Shard 1/4 of 11 items: 1, 5, 9.
  std::vector<int> indices;
  for (const BatchItem& item : selectShard(items, Shard{1, 4})) indices.push_back(item.index);
  EXPECT_THAT(indices, ElementsAre(1, 5, 9));
  // The shard key is the manifest index, not the position in the vector given.
  const std::vector<BatchItem> odd = selectShard(items, Shard{1, 2});
  indices.clear();
  for (const BatchItem& item : selectShard(odd, Shard{1, 2})) indices.push_back(item.index);
  EXPECT_THAT(indices, ElementsAre(1, 3, 5, 7, 9));
}

TEST(BatchShard, SelectShardRejectsAnInvalidShard) {
  const std::vector<BatchItem> items = fakeItems(3);
  EXPECT_EQ(errorMessage([&] {
              selectShard(items, Shard{2, 2});
            }),
            "shard '2/2': the shard index must be in 0..1 (shards are 0-based: I/N with 0 <= I < N)");
  EXPECT_EQ(errorMessage([&] { selectShard(items, Shard{0, 0}); }), "shard '0/0': the shard count must be at least 1");
}

TEST(BatchShard, EachShardHasItsOwnSummaryPath) {
  EXPECT_EQ(batchSummaryPath("/results"), "/results/summary.csv");
  EXPECT_EQ(batchSummaryPath("/results", Shard{0, 1}), "/results/summary.csv");
  EXPECT_EQ(batchSummaryPath("/results", Shard{2, 8}), "/results/summary-2-of-8.csv");
}

TEST(BatchRun, OneFailingJobDoesNotStopTheOthersAndItsMessageReachesTheCsv) {
  TemporaryDirectory folder;
  const std::vector<BatchItem> items = fakeItems(4, folder.path().string());
  std::atomic<int> calls{0};
  const BatchJob job = [&](const BatchItem& item) -> BatchFields {
    ++calls;
    if (item.index == 1) throw Error("cannot read scan 'scan1.ply': line 7 has 2 coordinates, expected 3");
    if (item.index == 2) throw std::runtime_error("out of memory, \"roughly\"");
    return {{"mean_error_mm", std::to_string(item.index) + ".5"}};
  };
  for (int jobs : {1, 3}) {
    calls = 0;
    const BatchSummary summary = runBatch(items, job, {}, batchOptions(jobs));
    EXPECT_EQ(calls.load(), 4);
    EXPECT_EQ(summary.registered, 2);
    EXPECT_EQ(summary.resumed, 0);
    EXPECT_EQ(summary.failed, 2);
    EXPECT_THAT(statuses(summary), ElementsAre(BatchStatus::Registered, BatchStatus::Failed, BatchStatus::Failed,
                                               BatchStatus::Registered));
    EXPECT_EQ(summary.results[1].message, "cannot read scan 'scan1.ply': line 7 has 2 coordinates, expected 3");
    EXPECT_EQ(summary.results[2].message, "out of memory, \"roughly\"");
    EXPECT_TRUE(summary.results[1].fields.empty());
    EXPECT_EQ(summary.results[3].fields, (BatchFields{{"mean_error_mm", "3.5"}}));
    for (int i = 0; i < 4; ++i) EXPECT_EQ(summary.results[i].item.scan_path, items[i].scan_path);
  }

  BatchSummary summary = runBatch(items, job, {});
  for (BatchItemResult& result : summary.results) result.seconds = 0.25;  // times vary; fix them for the bytes
  const std::string csv_path = batchSummaryPath(folder.path().string());
  writeBatchSummaryCsv(csv_path, summary);
  const std::string root = folder.path().string();
  EXPECT_EQ(readFileBytes(csv_path),
            "index,line,scan,output_dir,status,seconds,message,resumed,mean_error_mm\r\n"
            "0,1,scan0.ply," +
                root +
                "/scan0,registered,0.250,,no,0.5\r\n"
                "1,2,scan1.ply," +
                root +
                "/scan1,failed,0.250,"
                "\"cannot read scan 'scan1.ply': line 7 has 2 coordinates, expected 3\",no,\r\n"
                "2,3,scan2.ply," +
                root +
                "/scan2,failed,0.250,\"out of memory, \"\"roughly\"\"\",no,\r\n"
                "3,4,scan3.ply," +
                root + "/scan3,registered,0.250,,no,3.5\r\n");
}

TEST(BatchRun, ASecondRunResumesCompletedItemsWithTheirRecordsWithoutCallingTheJob) {
  TemporaryDirectory folder;
  const std::vector<BatchItem> items = fakeItems(5, folder.path().string());
  std::set<int> broken = {3};
  std::mutex called_mutex;
  std::vector<int> called;
  const BatchJob job = [&](const BatchItem& item) -> BatchFields {
    {
      std::lock_guard<std::mutex> lock(called_mutex);
      called.push_back(item.index);
    }
    if (broken.count(item.index)) throw Error("corrupt scan");
    fs::create_directories(item.output_dir);
    writeFileBytes((fs::path(item.output_dir) / "report.json").string(), "{\"ok\": true}");
    return {{"mean", std::to_string(item.index)}};
  };
  const CompletionCheck done = [](const BatchItem& item) -> std::optional<BatchRecord> {
    if (readFileBytes((fs::path(item.output_dir) / "report.json").string()) != "{\"ok\": true}") return std::nullopt;
    return BatchRecord{1.5 + item.index, {{"mean", std::to_string(item.index)}}};
  };
  // A half-written output of item 4 from an earlier crash does not count as complete.
  fs::create_directories(items[4].output_dir);
  writeFileBytes((fs::path(items[4].output_dir) / "report.json").string(), "{\"ok\": tr");

  const BatchSummary first = runBatch(items, job, done, batchOptions(2));
  EXPECT_EQ(first.registered, 4);
  EXPECT_EQ(first.failed, 1);
  std::sort(called.begin(), called.end());
  EXPECT_THAT(called, ElementsAre(0, 1, 2, 3, 4));

  called.clear();
  broken.clear();  // the corrupt scan was replaced
  const BatchSummary second = runBatch(items, job, done, batchOptions(2));
  EXPECT_THAT(called, ElementsAre(3));
  EXPECT_EQ(second.registered, 1);
  EXPECT_EQ(second.resumed, 4);
  EXPECT_EQ(second.failed, 0);
  EXPECT_THAT(statuses(second), ::testing::Each(BatchStatus::Registered));
  for (int i : {0, 1, 2, 4}) {
    EXPECT_TRUE(second.results[i].resumed) << i;
    EXPECT_EQ(second.results[i].seconds, 1.5 + i);  // the record's time and fields
    EXPECT_EQ(second.results[i].fields, (BatchFields{{"mean", std::to_string(i)}}));
    EXPECT_EQ(second.results[i].message, "");
  }
  EXPECT_FALSE(second.results[3].resumed);

  called.clear();
  const BatchSummary third = runBatch(items, job, done);
  EXPECT_TRUE(called.empty());
  EXPECT_EQ(third.resumed, 5);
  EXPECT_EQ(third.registered, 0);
}

TEST(BatchRun, ACompletionCheckThatThrowsFailsOnlyThatItem) {
  const std::vector<BatchItem> items = fakeItems(3);
  const CompletionCheck check = [](const BatchItem& item) -> std::optional<BatchRecord> {
    if (item.index == 0) throw Error("report.json of scan0 is not JSON");
    return std::nullopt;
  };
  const BatchSummary summary = runBatch(
      items, [](const BatchItem&) { return BatchFields{}; }, check);
  EXPECT_THAT(statuses(summary), ElementsAre(BatchStatus::Failed, BatchStatus::Registered, BatchStatus::Registered));
  EXPECT_EQ(summary.results[0].message, "completion check failed: report.json of scan0 is not JSON");
}

TEST(BatchRun, TwoJobsRunTwoItemsAtOnce) {
  // Each job waits until two items are in flight together: no wall-clock limit that a
  // loaded machine could exceed; a runner that never runs two at once hangs here, and the
  // tests' ctest TIMEOUT (tests/CMakeLists.txt) fails it.
  const std::vector<BatchItem> items = fakeItems(4);
  std::mutex mutex;
  std::condition_variable changed;
  int in_flight = 0;
  int most_in_flight = 0;
  const BatchJob job = [&](const BatchItem&) -> BatchFields {
    std::unique_lock<std::mutex> lock(mutex);
    ++in_flight;
    most_in_flight = std::max(most_in_flight, in_flight);
    changed.notify_all();
    changed.wait(lock, [&] { return most_in_flight >= 2; });
    --in_flight;
    return {{"thread_peak", std::to_string(most_in_flight)}};
  };
  const BatchSummary summary = runBatch(items, job, {}, batchOptions(2));
  EXPECT_EQ(summary.registered, 4);
  EXPECT_EQ(summary.failed, 0);
  EXPECT_EQ(most_in_flight, 2);  // never more than jobs
}

TEST(BatchRun, ResultsKeepManifestOrderWhenItemsFinishOutOfOrder) {
  // Item 0 finishes only after item 1 has been reported (an unbounded wait, as above), so
  // items finish in the order 1, 0.
  const std::vector<BatchItem> items = fakeItems(2);
  std::mutex mutex;
  std::condition_variable changed;
  bool second_reported = false;
  const BatchJob job = [&](const BatchItem& item) -> BatchFields {
    if (item.index == 0) {
      std::unique_lock<std::mutex> lock(mutex);
      changed.wait(lock, [&] { return second_reported; });
    }
    return {{"item", std::to_string(item.index)}};
  };
  std::vector<int> finished;
  const BatchItemCallback on_done = [&](const BatchItemResult& result, int, int) {
    std::lock_guard<std::mutex> lock(mutex);
    finished.push_back(result.item.index);
    if (result.item.index == 1) second_reported = true;
    changed.notify_all();
  };
  const BatchSummary summary = runBatch(items, job, {}, batchOptions(2), on_done);
  EXPECT_THAT(finished, ElementsAre(1, 0));
  EXPECT_EQ(summary.results[0].item.index, 0);
  EXPECT_EQ(summary.results[0].fields, (BatchFields{{"item", "0"}}));
  EXPECT_EQ(summary.results[1].fields, (BatchFields{{"item", "1"}}));
}

TEST(BatchRun, FieldsNamedLikeFixedColumnsOrRepeatedFailTheItem) {
  const std::vector<BatchItem> items = fakeItems(3);
  const BatchJob job = [](const BatchItem& item) -> BatchFields {
    if (item.index == 0) return {{"status", "great"}};
    if (item.index == 1) return {{"rms", "1"}, {"rms", "2"}};
    return {{"rms", "3"}};
  };
  const BatchSummary summary = runBatch(items, job, {});
  EXPECT_THAT(statuses(summary), ElementsAre(BatchStatus::Failed, BatchStatus::Failed, BatchStatus::Registered));
  EXPECT_EQ(summary.results[0].message,
            "the job returned a field named 'status', which is a fixed summary column; rename it");
  EXPECT_EQ(summary.results[1].message, "the job returned the field 'rms' twice");
  EXPECT_TRUE(summary.results[0].fields.empty());
}

TEST(BatchRunLocked, AnItemLockedElsewhereIsPutOffAndResumedWhenItsHolderCompletedIt) {
  TemporaryDirectory folder;
  const std::vector<BatchItem> items = fakeItems(3, folder.path().string());
  const auto done_file = [](const BatchItem& item) { return (fs::path(item.output_dir) / "done").string(); };
  std::mutex called_mutex;
  std::vector<int> called;
  const BatchJob job = [&](const BatchItem& item) -> BatchFields {
    {
      std::lock_guard<std::mutex> lock(called_mutex);
      called.push_back(item.index);
    }
    writeFileBytes(done_file(item), "7");
    return {{"mean", "1"}};
  };
  const CompletionCheck complete = [&](const BatchItem& item) -> std::optional<BatchRecord> {
    if (!fs::exists(done_file(item))) return std::nullopt;
    return BatchRecord{2.0, {{"mean", readFileBytes(done_file(item))}}};
  };
  // Another holder (here: this test) has item 0's folder; it completes the item and lets go
  // once the runner has put it off.
  std::optional<FolderLock> other = FolderLock::acquire(items[0].output_dir);
  std::mutex wait_mutex;
  std::condition_variable waited;
  std::vector<std::string> waits;
  BatchOptions options = batchOptions(1, true);
  options.on_wait = [&](const BatchItem& item, const std::string& holder) {
    std::lock_guard<std::mutex> lock(wait_mutex);
    waits.push_back(item.scan_path + " held by " + holder);
    waited.notify_all();
  };
  std::thread holder([&] {
    std::unique_lock<std::mutex> lock(wait_mutex);
    waited.wait(lock, [&] { return !waits.empty(); });
    writeFileBytes(done_file(items[0]), "5");
    other.reset();
  });
  const BatchSummary summary = runBatch(items, job, complete, options);
  holder.join();
  EXPECT_THAT(waits, ElementsAre("scan0.ply held by process " + std::to_string(::getpid())));
  EXPECT_THAT(called, ElementsAre(1, 2));
  EXPECT_TRUE(summary.results[0].resumed);
  EXPECT_EQ(summary.results[0].fields, (BatchFields{{"mean", "5"}}));
  EXPECT_EQ(summary.results[0].message,
            "completed by process " + std::to_string(::getpid()) + " while this run waited");
  EXPECT_EQ(summary.registered, 2);
  EXPECT_EQ(summary.resumed, 1);
}

TEST(BatchRunLocked, AnItemPutOffWhoseHolderDiedUnfinishedIsRunAfterTheOthers) {
  TemporaryDirectory folder;
  const std::vector<BatchItem> items = fakeItems(2, folder.path().string());
  std::vector<int> called;
  const BatchJob job = [&](const BatchItem& item) -> BatchFields {
    called.push_back(item.index);
    return {};
  };
  std::optional<FolderLock> other = FolderLock::acquire(items[0].output_dir);
  BatchOptions options = batchOptions(1, true);
  options.on_wait = [&](const BatchItem&, const std::string&) { other.reset(); };
  const BatchSummary summary = runBatch(items, job, {}, options);
  EXPECT_THAT(called, ElementsAre(1, 0));
  EXPECT_EQ(summary.registered, 2);
  EXPECT_FALSE(summary.results[0].resumed);
  EXPECT_EQ(summary.results[0].message, "");
}

TEST(BatchRunLocked, LeftoversOfAKilledWriteAreRemovedBeforeTheCheckAndTheJob) {
  TemporaryDirectory folder;
  const std::vector<BatchItem> items = fakeItems(1, folder.path().string());
  fs::create_directories(items[0].output_dir);
  writeFileBytes(items[0].output_dir + "/registered.ply.tmp-9c0ffee", "ply\nformat");
  writeFileBytes(items[0].output_dir + "/notes.txt", "mine");
  std::vector<std::string> seen;
  const CompletionCheck complete = [&](const BatchItem& item) -> std::optional<BatchRecord> {
    for (const auto& entry : fs::directory_iterator(item.output_dir)) seen.push_back(entry.path().filename().string());
    return std::nullopt;
  };
  const BatchJob job = [](const BatchItem&) { return BatchFields{}; };
  EXPECT_EQ(runBatch(items, job, complete, batchOptions(1, true)).registered, 1);
  std::sort(seen.begin(), seen.end());
  EXPECT_THAT(seen, ElementsAre(kFolderLockFile, "notes.txt"));
  // Without locks nothing is removed (another writer might own the file).
  writeFileBytes(items[0].output_dir + "/registered.ply.tmp-9c0ffee", "ply\nformat");
  runBatch(items, job, {}, batchOptions(1, false));
  EXPECT_TRUE(fs::exists(items[0].output_dir + "/registered.ply.tmp-9c0ffee"));
}

TEST(BatchRunLocked, AFolderThatCannotBeLockedFailsOnlyItsItem) {
  TemporaryDirectory folder;
  std::vector<BatchItem> items = fakeItems(2, folder.path().string());
  writeFileBytes(folder.file("blocker"), "a file where a folder should be");
  items[0].output_dir = folder.file("blocker/scan0");
  const BatchSummary summary = runBatch(
      items, [](const BatchItem&) { return BatchFields{}; }, {}, batchOptions(2, true));
  EXPECT_THAT(statuses(summary), ElementsAre(BatchStatus::Failed, BatchStatus::Registered));
  EXPECT_THAT(summary.results[0].message, HasSubstr("cannot create the folder '" + folder.file("blocker/scan0") + "'"));
}

TEST(BatchRun, RejectsNoJobsOrNoJobFunction) {
  const std::vector<BatchItem> items = fakeItems(2);
  const BatchJob job = [](const BatchItem&) { return BatchFields{}; };
  EXPECT_EQ(errorMessage([&] { runBatch(items, job, {}, batchOptions(0)); }),
            "batch: the number of parallel jobs must be at least 1, got 0");
  EXPECT_EQ(errorMessage([&] { runBatch(items, BatchJob{}, {}); }), "batch: no job function given");
  const BatchSummary none = runBatch({}, job, {}, batchOptions(4));
  EXPECT_TRUE(none.results.empty());
  EXPECT_EQ(none.registered + none.resumed + none.failed, 0);
}

TEST(BatchProgress, CalledOncePerItemWithIncreasingCountsOneCallAtATime) {
  const int total = 24;
  const std::vector<BatchItem> items = fakeItems(total);
  const BatchJob job = [](const BatchItem& item) -> BatchFields {
    if (item.index % 5 == 4) throw Error("bad scan");
    std::this_thread::sleep_for(std::chrono::microseconds(200 * (item.index % 3)));
    return {};
  };
  const CompletionCheck check = [](const BatchItem& item) -> std::optional<BatchRecord> {
    if (item.index % 7 != 0) return std::nullopt;
    return BatchRecord{};
  };
  std::atomic<bool> inside{false};
  std::atomic<int> overlaps{0};
  std::vector<int> dones;
  std::vector<int> totals;
  std::multiset<int> indices;
  int registered = 0, resumed = 0, failed = 0;
  const BatchItemCallback on_done = [&](const BatchItemResult& result, int done, int count) {
    if (inside.exchange(true)) ++overlaps;
    dones.push_back(done);
    totals.push_back(count);
    indices.insert(result.item.index);
    registered += result.status == BatchStatus::Registered && !result.resumed;
    resumed += result.resumed;
    failed += result.status == BatchStatus::Failed;
    std::this_thread::sleep_for(std::chrono::microseconds(300));  // widen the window for an overlap
    inside = false;
  };
  const BatchSummary summary = runBatch(items, job, check, batchOptions(4), on_done);
  EXPECT_EQ(overlaps.load(), 0);
  std::vector<int> expected_dones(total);
  for (int i = 0; i < total; ++i) expected_dones[i] = i + 1;
  EXPECT_EQ(dones, expected_dones);
  EXPECT_EQ(totals, std::vector<int>(total, total));
  std::multiset<int> expected_indices;
  for (int i = 0; i < total; ++i) expected_indices.insert(i);
  EXPECT_EQ(indices, expected_indices);
  // Resumed: 0, 7, 14, 21. Failed: 4, 9, 19 (14 is resumed before its job could fail).
  EXPECT_EQ(summary.resumed, 4);
  EXPECT_EQ(summary.failed, 3);
  EXPECT_EQ(summary.registered, 17);
  EXPECT_EQ(registered, summary.registered);
  EXPECT_EQ(resumed, summary.resumed);
  EXPECT_EQ(failed, summary.failed);
}

TEST(BatchProgress, ACallbackThatThrowsStopsStartingItemsAndIsRethrown) {
  const std::vector<BatchItem> items = fakeItems(6);
  int calls = 0;
  const BatchJob job = [&](const BatchItem&) {
    ++calls;
    return BatchFields{};
  };
  const BatchItemCallback on_done = [](const BatchItemResult&, int done, int) {
    if (done == 2) throw Error("terminal closed");
  };
  EXPECT_EQ(errorMessage([&] { runBatch(items, job, {}, batchOptions(1), on_done); }), "terminal closed");
  EXPECT_EQ(calls, 2);
}

TEST(BatchSummaryCsv, QuotesCommasQuotesAndNewlinesAndTakesTheUnionOfFieldsInFirstSeenOrder) {
  TemporaryDirectory folder;
  BatchSummary summary;
  summary.results.push_back({BatchItem{0, 2, "/scans/a,b.ply", "out/a,b"},
                             BatchStatus::Registered,
                             12.3456,
                             "",
                             {{"mean_mm", "3.1"}, {"p95_mm", "7.0"}}});
  summary.results.push_back({BatchItem{1, 3, "/scans/say \"hi\".ply", "out/say \"hi\""},
                             BatchStatus::Failed,
                             0.5,
                             "stage 'landmarks' failed:\nno head found\r\nretry",
                             {}});
  summary.results.push_back({BatchItem{2, 5, "/scans/c.ply", "out/c"},
                             BatchStatus::Registered,
                             4.25,
                             "",
                             {{"note", "kept, as is"}, {"mean_mm", "2.0"}},
                             true});
  summary.registered = 1;
  summary.failed = 1;
  summary.resumed = 1;
  const std::string path = folder.file("nested/deeper/summary.csv");  // parent folders are created
  writeBatchSummaryCsv(path, summary);
  EXPECT_EQ(readFileBytes(path),
            "index,line,scan,output_dir,status,seconds,message,resumed,mean_mm,p95_mm,note\r\n"
            "0,2,\"/scans/a,b.ply\",\"out/a,b\",registered,12.346,,no,3.1,7.0,\r\n"
            "1,3,\"/scans/say \"\"hi\"\".ply\",\"out/say \"\"hi\"\"\",failed,0.500,"
            "\"stage 'landmarks' failed:\nno head found\r\nretry\",no,,,\r\n"
            "2,5,/scans/c.ply,out/c,registered,4.250,,yes,2.0,,\"kept, as is\"\r\n");
  // Written atomically: no temporary file is left beside it.
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder.path() / "nested/deeper")) {
    names.push_back(entry.path().filename().string());
  }
  EXPECT_THAT(names, ElementsAre("summary.csv"));
}

TEST(BatchSummaryCsv, RejectsAFieldNamedLikeAFixedColumn) {
  TemporaryDirectory folder;
  BatchSummary summary;
  summary.results.push_back({BatchItem{0, 1, "a.ply", "out/a"}, BatchStatus::Registered, 1.0, "", {{"seconds", "9"}}});
  const std::string path = folder.file("summary.csv");
  EXPECT_EQ(errorMessage([&] { writeBatchSummaryCsv(path, summary); }),
            "batch summary '" + path + "': the field 'seconds' of scan 'a.ply' has the name of a fixed column");
  EXPECT_FALSE(fs::exists(path));
}

}  // namespace
}  // namespace humanfit
