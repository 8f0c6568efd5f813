#pragma once
// Turns library progress callbacks into a progress bar on a terminal (stderr) and into
// plain lines, one per stage, when stderr is not a terminal (logs, CI).

#include <string>

#include "humanfit/core/progress.h"

namespace humanfit::cli {

class ProgressPrinter {
 public:
  ProgressPrinter();
  ~ProgressPrinter();
  ProgressCallback callback();

 private:
  void report(const std::string& stage, double fraction);
  void finishLine();
  bool terminal_;
  std::string current_stage_;
  int last_percent_ = -1;
};

}  // namespace humanfit::cli
