#pragma once
// The batch runner behind `humanfit register --manifest LIST.txt -o OUTDIR [--jobs N]
// [--shard I/N]`: many scans, each registered by a caller-given job into its own output
// folder, several at once, resumable, one failure never stopping the others, and a summary
// CSV at the end. It is generic: it knows nothing of registration; the CLI passes the job
// (run the pipeline on one scan) and the completion check (its report.json says ok).
//
// Manifest: a text file, one scan path per line. Surrounding whitespace (spaces, tabs, a
// CR of CRLF files) is trimmed; blank lines and lines whose first non-blank character is
// '#' are ignored; relative paths are relative to the manifest's folder. Scan k (0-based,
// in manifest order, counting scans only) is written to OUTDIR/<scan file stem>.
//
// Shards split one manifest across machines with no coordination: shard I of N (I is
// 0-BASED, 0 <= I < N) takes the scans whose manifest index k satisfies k % N == I, so the
// N shards together cover every scan exactly once. With a Slurm job array, whose
// SLURM_ARRAY_TASK_ID runs over the --array range, use a 0-based range:
//
//   #SBATCH --array=0-9
//   #SBATCH --cpus-per-task=4
//   humanfit register --manifest scans.txt -o out --jobs 4 --shard ${SLURM_ARRAY_TASK_ID}/10
//
// and likewise `parallel humanfit register --manifest scans.txt -o out --shard {}/4
// ::: 0 1 2 3` with GNU parallel, or JOB_COMPLETION_INDEX in an indexed Kubernetes Job.
// Each shard should write its own summary (batchSummaryPath) so shards sharing OUTDIR do
// not replace each other's.

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace humanfit {

// One scan of a manifest.
struct BatchItem {
  int index = 0;           // 0-based position among the manifest's scans (the shard key)
  int line = 0;            // 1-based line of the manifest it was read from
  std::string scan_path;   // the scan file, relative paths resolved against the manifest's folder
  std::string output_dir;  // OUTDIR/<stem>, unique within the manifest
};

// Reads the manifest at `manifest_path` and assigns every scan its output folder under
// `output_root`.
//
// Inputs:
//   manifest_path  the manifest text file (format above)
//   output_root    OUTDIR; output_dir = output_root / <name>
// Output: the scans in manifest order, index 0, 1, 2, ...
// Output names: the scan file's stem ("scans/a.ply" -> "a"). When several scans share a
//   stem, the first keeps it and the later ones, in manifest order, get "<stem>_2",
//   "<stem>_3", ..., skipping any name that another scan's own stem already takes; the
//   names depend only on the manifest's content.
// Throws humanfit::Error naming the manifest when it cannot be read, lists no scan, a line
//   names no file ("dir/", "."), or two lines name the same scan (compared after
//   resolving and lexically normalising the paths; the message names both lines).
// Nothing is checked on disk beyond reading the manifest: a missing scan is the job's
// failure, reported per item.
std::vector<BatchItem> readManifest(const std::string& manifest_path, const std::string& output_root);

// Shard I of N (0-based index, 0 <= index < count).
struct Shard {
  int index = 0;
  int count = 1;
};

// Parses "I/N" (decimal digits only, no signs or spaces; 0 <= I < N).
// Throws humanfit::Error quoting `text` and saying what is wrong ("3/3": the index must be
// 0..2, 0-based).
Shard parseShard(const std::string& text);

// The items of `items` whose manifest index satisfies index % shard.count == shard.index,
// in their order. Throws humanfit::Error when the shard is invalid (count < 1, index out of
// 0..count-1).
std::vector<BatchItem> selectShard(const std::vector<BatchItem>& items, const Shard& shard);

enum class BatchStatus { Registered, Failed };

// "registered", "failed" (the CSV's status column).
std::string batchStatusName(BatchStatus status);

// Extra per-item values a job returns (e.g. {"mean_error_mm", "3.2"}), in the job's order.
using BatchFields = std::vector<std::pair<std::string, std::string>>;

// The record of an item whose outputs an earlier run (or another process) completed, read
// back from those outputs: its time and its fields as the job returned them then.
struct BatchRecord {
  double seconds = 0.0;
  BatchFields fields;
};

struct BatchItemResult {
  BatchItem item;
  BatchStatus status = BatchStatus::Failed;
  // Registered by this run: the job's wall time (until it returned or threw). Resumed: the
  // record's seconds.
  double seconds = 0.0;
  std::string message;   // failed: the exception's what(); otherwise "" or a note (see runBatch)
  BatchFields fields;    // registered: what the job returned, or the record's fields
  bool resumed = false;  // registered before this run (the completion check's record)
};

// Processes one item: writes its outputs under item.output_dir (creating the folder is the
// job's business, as is writing its outputs atomically) and returns extra summary fields.
// Failure is reported by throwing (any exception). Called concurrently from several threads
// when jobs > 1, each call with a different item.
using BatchJob = std::function<BatchFields(const BatchItem&)>;

// The record of the item when its outputs already exist and are complete, so the job is not
// run; nothing when they are not. Called from the worker threads like the job. An empty
// function means nothing is complete.
using CompletionCheck = std::function<std::optional<BatchRecord>(const BatchItem&)>;

// Called once per item when it finishes (any status). done = items finished so far
// including this one (1..total, increasing by one per call), total = items.size().
// Calls come from the worker threads but never two at once (the runner holds a lock around
// each call), so the callback needs no locking of its own; it should return quickly.
using BatchItemCallback = std::function<void(const BatchItemResult& result, int done, int total)>;

// Called when an item's folder is locked by someone else (holder: folderLockHolder's
// words), so the item is put off until the others are done. Called like BatchItemCallback,
// never two at once with each other or with it.
using BatchWaitCallback = std::function<void(const BatchItem& item, const std::string& holder)>;

struct BatchOptions {
  // Items processed at once, each on its own thread. Use the machine's cores divided by
  // the threads one job uses itself. Must be >= 1.
  int jobs = 1;
  // Take each item's folder lock (batch_lock.h; the folder is created for it) around its
  // completion check and job, and remove the leftovers of atomic writes killed mid-way
  // (removeAtomicWriteLeftovers) under it, so two processes running the same items into the
  // same folders never write one folder at once and every temporary file found is stale.
  bool lock_output_dirs = false;
  BatchWaitCallback on_wait;  // optional
};

// Checks jobs >= 1; throws humanfit::Error naming the field. runBatch calls it.
void validateBatchOptions(const BatchOptions& options);

struct BatchSummary {
  std::vector<BatchItemResult> results;  // one per item, in the order of the items given
  int registered = 0;                    // by this run's jobs
  int resumed = 0;                       // complete before (registered, resumed)
  int failed = 0;
};

// Runs `job` on every item not already complete.
//
// Items are claimed in the given (manifest) order by options.jobs threads (the calling
// thread is one of them). For each item: if is_complete(item) gives a record, the item is
// Registered and resumed with the record's seconds and fields, and the job is not called;
// otherwise the job runs and the item is Registered with the job's fields, or Failed with
// the message of whatever it threw (std::exception::what(), or "unknown exception"); a
// completion check that throws also fails the item. A job returning (or a record holding) a
// field whose key repeats one of its own keys or names a fixed summary column
// (batchSummaryFixedColumns) fails the item saying so. Failures never stop the other items.
//
// With options.lock_output_dirs, an item whose folder lock another process (or thread)
// holds is put off (options.on_wait is told) and taken up again once no other item is left
// to claim, then waiting for the lock; when the other holder completed it meanwhile, it is
// resumed with the message "completed by <holder> while this run waited". An item whose
// folder cannot be created, locked or cleaned fails with that message.
//
// Throws humanfit::Error if options.jobs < 1 or job is empty (before running anything).
// If on_item_done or on_wait throws, no further items are started, the running ones finish,
// and the first such exception is rethrown after all threads have joined.
BatchSummary runBatch(const std::vector<BatchItem>& items, const BatchJob& job, const CompletionCheck& is_complete,
                      const BatchOptions& options = {}, const BatchItemCallback& on_item_done = {});

// The summary's first columns, in order: index, line, scan, output_dir, status, seconds,
// message, resumed.
const std::vector<std::string>& batchSummaryFixedColumns();

// Where the runner's summary goes: OUTDIR/summary.csv for a whole manifest (count 1),
// OUTDIR/summary-<I>-of-<N>.csv for shard I of N, so shards sharing OUTDIR keep theirs.
std::string batchSummaryPath(const std::string& output_root, const Shard& shard = {});

// Writes the summary as CSV (RFC 4180: CRLF line ends, fields containing a comma, double
// quote, CR or LF enclosed in double quotes with inner quotes doubled), atomically
// (writeFileAtomically), creating the parent folder if needed.
// Columns: the fixed ones (seconds with 3 decimals, resumed "yes" or "no"), then the
// union of the jobs' field keys in order of first appearance over the results in order
// (stable whatever order the threads finished in); an item lacking a key has an empty cell.
// Throws humanfit::Error naming the file when it cannot be written.
void writeBatchSummaryCsv(const std::string& path, const BatchSummary& summary);

}  // namespace humanfit
