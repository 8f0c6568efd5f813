#pragma once
// The process's peak resident memory (VmHWM of /proc/self/status), to check that reading a
// file whose header declares billions of bytes or elements did not allocate and fill them.

#include <fstream>
#include <string>

namespace humanfit::testing {

// Peak resident set size in bytes so far; 0 where /proc/self/status has no VmHWM line.
inline long long peakResidentBytes() {
  std::ifstream status("/proc/self/status");
  std::string key;
  long long kilobytes = 0;
  while (status >> key) {
    if (key == "VmHWM:") {
      status >> kilobytes;
      return kilobytes * 1024;
    }
    status.ignore(1 << 12, '\n');
  }
  return 0;
}

}  // namespace humanfit::testing
