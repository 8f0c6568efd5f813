#include "progress_printer.h"

#include <unistd.h>

#include <cstdio>

namespace humanfit::cli {

ProgressPrinter::ProgressPrinter() : terminal_(isatty(fileno(stderr)) != 0) {}

ProgressPrinter::~ProgressPrinter() { finishLine(); }

ProgressCallback ProgressPrinter::callback() {
  return [this](const std::string& stage, double fraction) { report(stage, fraction); };
}

void ProgressPrinter::finishLine() {
  if (terminal_ && !current_stage_.empty()) std::fputc('\n', stderr);
  current_stage_.clear();
}

void ProgressPrinter::report(const std::string& stage, double fraction) {
  if (stage != current_stage_) {
    finishLine();
    current_stage_ = stage;
    last_percent_ = -1;
    if (!terminal_) std::fprintf(stderr, "%s...\n", stage.c_str());
  }
  if (!terminal_) return;
  const int percent = fraction < 0 ? -1 : static_cast<int>(fraction * 100.0 + 0.5);
  if (percent == last_percent_ && percent >= 0) return;
  last_percent_ = percent;
  constexpr int kWidth = 30;
  const int filled = percent < 0 ? 0 : percent * kWidth / 100;
  std::fprintf(stderr, "\r%-28.28s [%.*s%*s] %3d%%", stage.c_str(), filled, "##############################",
               kWidth - filled, "", percent < 0 ? 0 : percent);
  std::fflush(stderr);
}

}  // namespace humanfit::cli
