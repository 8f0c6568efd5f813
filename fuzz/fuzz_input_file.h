#pragma once
// The input of a libFuzzer harness as a file: readers that take a path get each input
// written to one file of this process, named with the extension the reader dispatches on.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace humanfit::fuzz {

// Writes `data` to this process's input file with `extension` (".ply") and returns its path.
inline const std::string& writeInputFile(const std::uint8_t* data, std::size_t size, const char* extension) {
  static const std::string path =
      (std::filesystem::temp_directory_path() / ("humanfit_fuzz_" + std::to_string(::getpid()) + extension)).string();
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace humanfit::fuzz
