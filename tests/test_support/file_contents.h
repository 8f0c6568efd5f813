#pragma once
// Whole-file reads and writes of raw bytes, for tests that hand-craft input files or check
// what a writer produced.

#include <fstream>
#include <iterator>
#include <string>

namespace humanfit::testing {

// Creates or replaces the file at `path` with exactly `bytes` (no newline translation).
inline void writeFileBytes(const std::string& path, const std::string& bytes) {
  std::ofstream stream(path, std::ios::binary);
  stream.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// The bytes of the file at `path`, or "" when it cannot be opened.
inline std::string readFileBytes(const std::string& path) {
  std::ifstream stream(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(stream), std::istreambuf_iterator<char>());
}

}  // namespace humanfit::testing
