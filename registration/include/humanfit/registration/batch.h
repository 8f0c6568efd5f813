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
#include <string>
#include <utility>
#include <vector>

namespace humanfit {

// One scan of a manifest.
struct BatchItem {
  int index = 0;            // 0-based position among the manifest's scans (the shard key)
  int line = 0;             // 1-based line of the manifest it was read from
  std::string scan_path;    // the scan file, relative paths resolved against the manifest's folder
  std::string output_dir;   // OUTDIR/<stem>, unique within the manifest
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

enum class BatchStatus { Registered, Skipped, Failed };

// "registered", "skipped", "failed" (the CSV's status column).
std::string batchStatusName(BatchStatus status);

// Extra per-item values a job returns (e.g. {"mean_error_mm", "3.2"}), in the job's order.
using BatchFields = std::vector<std::pair<std::string, std::string>>;

struct BatchItemResult {
  BatchItem item;
  BatchStatus status = BatchStatus::Failed;
  double seconds = 0.0;    // wall time of the job (until it returned or threw); 0 when skipped
  std::string message;     // the exception's what() when failed, "" otherwise
  BatchFields fields;      // what the job returned (registered items only)
};

// Processes one item: writes its outputs under item.output_dir (creating the folder is the
// job's business, as is writing its outputs atomically) and returns extra summary fields.
// Failure is reported by throwing (any exception). Called concurrently from several threads
// when jobs > 1, each call with a different item.
using BatchJob = std::function<BatchFields(const BatchItem&)>;

// True when the item's outputs already exist and are complete, so it is skipped. Called
// from the worker threads like the job. An empty function means nothing is complete.
using CompletionCheck = std::function<bool(const BatchItem&)>;

// Called once per item when it finishes (any status). done = items finished so far
// including this one (1..total, increasing by one per call), total = items.size().
// Calls come from the worker threads but never two at once (the runner holds a lock around
// each call), so the callback needs no locking of its own; it should return quickly.
using BatchItemCallback = std::function<void(const BatchItemResult& result, int done, int total)>;

struct BatchOptions {
  // Items processed at once, each on its own thread. Use the machine's cores divided by
  // the threads one job uses itself. Must be >= 1.
  int jobs = 1;
};

struct BatchSummary {
  std::vector<BatchItemResult> results;  // one per item, in the order of the items given
  int registered = 0;
  int skipped = 0;
  int failed = 0;
};

// Runs `job` on every item not already complete.
//
// Items are claimed in the given (manifest) order by options.jobs threads (the calling
// thread is one of them). For each item: if is_complete(item) it is Skipped and the job is
// not called; otherwise the job runs and the item is Registered with the job's fields, or
// Failed with the message of whatever it threw (std::exception::what(), or "unknown
// exception"); a completion check that throws also fails the item. A job returning a field
// whose key repeats one of its own keys or names a fixed summary column (index, line, scan,
// output_dir, status, seconds, message) fails the item saying so. Failures never stop the
// other items.
//
// Throws humanfit::Error if options.jobs < 1 or job is empty (before running anything).
// If on_item_done throws, no further items are started, the running ones finish, and the
// first such exception is rethrown after all threads have joined.
BatchSummary runBatch(const std::vector<BatchItem>& items, const BatchJob& job,
                      const CompletionCheck& is_complete, const BatchOptions& options = {},
                      const BatchItemCallback& on_item_done = {});

// Where the runner's summary goes: OUTDIR/summary.csv for a whole manifest (count 1),
// OUTDIR/summary-<I>-of-<N>.csv for shard I of N, so shards sharing OUTDIR keep theirs.
std::string batchSummaryPath(const std::string& output_root, const Shard& shard = {});

// Writes the summary as CSV (RFC 4180: CRLF line ends, fields containing a comma, double
// quote, CR or LF enclosed in double quotes with inner quotes doubled), atomically
// (writeFileAtomically), creating the parent folder if needed.
// Columns: index, line, scan, output_dir, status, seconds (3 decimals), message, then the
// union of the jobs' field keys in order of first appearance over the results in order
// (stable whatever order the threads finished in); an item lacking a key has an empty cell.
// Throws humanfit::Error naming the file when it cannot be written.
void writeBatchSummaryCsv(const std::string& path, const BatchSummary& summary);

}  // namespace humanfit
