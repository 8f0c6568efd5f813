#pragma once
// Helpers shared by the benchmark programs: the default model, loaded once on first use
// (so a filtered run only loads what it times), and the process's CPU time.
#include <ctime>

#include "humanfit/bodymodel/model_io.h"

namespace humanfit::bench {

inline const BodyModel& defaultModel() {
  static const BodyModel model = loadBodyModel(HUMANFIT_BENCH_DEFAULT_MODEL);
  return model;
}

// CPU seconds used by the process so far, all threads.
inline double processCpuSeconds() {
  timespec time{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &time);
  return time.tv_sec + 1e-9 * time.tv_nsec;
}

}  // namespace humanfit::bench
