#pragma once
// The contact sheet of a batch run, OUTDIR/index.html: one row per scan of the manifest (or
// shard) with its preview as a thumbnail, sorted worst first, each linking to its folder's
// preview.png and report.json. The CLI rewrites it as each scan finishes, so it can be
// watched during a long run (a browser's reload shows the scans done so far; the others
// are listed as pending at the end).
//
// Order: scans whose job failed (no registration), then the self-check's failed, suspect
// and ok, then scans still pending; within each, the larger 95th-percentile distance first,
// then manifest order.
//
// The page is XHTML-compatible HTML5 (every element closed, attributes quoted, text and
// attributes escaped), links are relative to the index's folder and percent-encoded, and a
// link or thumbnail is written only for a file that exists when the page is written.

#include <string>
#include <vector>

#include "humanfit/registration/batch.h"

namespace humanfit {

// One scan's row of the index.
struct BatchIndexRow {
  BatchItem item;
  std::string batch_status;  // "registered", "failed" (batchStatusName) or "pending"
  bool resumed = false;      // registered before this run
  std::string check;         // the self-check: "ok", "suspect", "failed", or "" when unknown
  std::string reasons;       // the self-check's reasons, "; "-separated
  std::string message;       // the job's error when it failed
  double mean_mm = -1.0;     // scan-to-registered distances in millimetres; < 0 when unknown
  double p95_mm = -1.0;
  bool has_preview = false;  // item.output_dir/preview.png exists
  bool has_report = false;   // item.output_dir/report.json exists
};

// The row of a finished item: its status and message from the runner, the check, reasons
// and distances (report units times its scale) from its folder's report.json when that
// parses, the files that exist. Never throws for a missing or unreadable report (the row
// then has no check or distances).
BatchIndexRow finishedIndexRow(const BatchItemResult& result);

// The row of an item not yet finished.
BatchIndexRow pendingIndexRow(const BatchItem& item);

// Where the index goes: OUTDIR/index.html for a whole manifest, OUTDIR/index-<I>-of-<N>.html
// for shard I of N (as batchSummaryPath).
std::string batchIndexPath(const std::string& output_root, const Shard& shard = {});

// Writes the index of `rows` (any order; sorted as above) to `path` atomically, creating its
// folder if needed. `title` heads the page (escaped). Throws humanfit::Error naming the file
// when it cannot be written.
void writeBatchIndexHtml(const std::string& path, std::vector<BatchIndexRow> rows, const std::string& title);

}  // namespace humanfit
