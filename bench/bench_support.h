#pragma once
// Helpers shared by the benchmark programs: the default model, loaded once on first use
// (so a filtered run only loads what it times), the process's CPU time, command-line
// flags of our own, and running an embedded Python script with Debian's /usr/bin/python3
// for the optional comparisons with Python libraries (Open3D in bench_normals, scipy in
// bench_spectral). Those libraries are bench-only and never project dependencies: a
// program checks pythonCanImport() once, says when the library is absent and then runs
// its own timings only.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

#include "humanfit/bodymodel/model_io.h"
#include "humanfit/core/statistics.h"

namespace humanfit::bench {

inline const BodyModel& defaultModel() {
  static const BodyModel model = loadBodyModel(HUMANFIT_BENCH_DEFAULT_MODEL);
  return model;
}

// The integer in environment variable `name` (at least `minimum`), or `fallback` when unset.
inline int environmentInt(const char* name, int fallback, int minimum) {
  const char* value = std::getenv(name);
  return value ? std::max(minimum, std::atoi(value)) : fallback;
}

// The number in environment variable `name`, or `fallback` when unset.
inline double environmentDouble(const char* name, double fallback) {
  const char* value = std::getenv(name);
  return value ? std::atof(value) : fallback;
}

inline double mean(const std::vector<double>& values) {
  return values.empty() ? 0.0 : std::accumulate(values.begin(), values.end(), 0.0) / values.size();
}

// The 95th percentile (core/statistics.h); 0 for no values.
inline double percentile95(std::vector<double> values) { return values.empty() ? 0.0 : quantile(values, 0.95); }

// CPU seconds used by the process so far, all threads.
inline double processCpuSeconds() {
  timespec time{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &time);
  return time.tv_sec + 1e-9 * time.tv_nsec;
}

// True (and `flag` removed from argv) when `flag` is among the arguments; call before
// benchmark::Initialize, which rejects flags it does not know.
inline bool takeFlag(int& argc, char** argv, const char* flag) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], flag) == 0) {
      for (int j = i; j + 1 < argc; ++j) argv[j] = argv[j + 1];
      --argc;
      return true;
    }
  }
  return false;
}

// Path prefix "/tmp/humanfit_<name>_<pid>" for a program's temporary files.
inline std::string temporaryStem(const std::string& name) {
  return "/tmp/humanfit_" + name + "_" + std::to_string(getpid());
}

// The Python interpreter of the comparisons: Debian's, whose python3-* packages
// (numpy, scipy, open3d) it imports; a python3 earlier on PATH may lack them.
constexpr const char* kPython = "/usr/bin/python3";

// Runs `command` in a shell; its standard output in `output`. False when the command
// could not be started or exited with a non-zero status.
inline bool runCapturingOutput(const std::string& command, std::string& output) {
  output.clear();
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return false;
  char buffer[4096];
  for (std::size_t read; (read = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) output.append(buffer, read);
  return pclose(pipe) == 0;
}

// True when kPython can import `module` (e.g. "scipy.sparse.linalg").
inline bool pythonCanImport(const std::string& module) {
  std::string output;
  return runCapturingOutput(std::string(kPython) + " -c 'import " + module + "' >/dev/null 2>&1", output);
}

// Runs the Python source `script` with kPython and `arguments` (shell words), prefixed by
// the environment assignments `environment` (e.g. "OMP_NUM_THREADS=1"); the script's
// standard output in `output` (its errors go to this program's standard error). The
// script is written to a temporary file, removed afterwards. False when the script
// could not be run or exited with a non-zero status.
inline bool runPython(const std::string& script, const std::string& arguments, std::string& output,
                      const std::string& environment = "") {
  const std::string script_file = temporaryStem("script") + ".py";
  {
    std::ofstream file(script_file);
    file << script;
    if (!file) return false;
  }
  const bool ok = runCapturingOutput(
      (environment.empty() ? "" : environment + " ") + kPython + " " + script_file + " " + arguments, output);
  std::remove(script_file.c_str());
  return ok;
}

}  // namespace humanfit::bench
