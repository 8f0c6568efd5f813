#include "humanfit/core/atomic_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "humanfit/core/error.h"

namespace humanfit {
namespace {

// A name next to `path` that no other file uses yet.
std::string unusedTemporaryName(const std::string& path) {
  std::random_device device;
  std::mt19937_64 generator((static_cast<std::uint64_t>(device()) << 32) ^ device());
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::ostringstream name;
    name << path << ".tmp-" << std::hex << generator();
    std::error_code ignored;
    if (!std::filesystem::exists(name.str(), ignored)) return name.str();
  }
  throw Error("cannot find an unused temporary file name next to '" + path + "'");
}

void removeQuietly(const std::string& path) {
  std::error_code ignored;
  std::filesystem::remove(path, ignored);
}

}  // namespace

void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const std::string temporary_path = unusedTemporaryName(path);
  try {
    std::ofstream stream;
    stream.open(temporary_path, std::ios::binary | std::ios::trunc);
    if (!stream) {
      throw Error("cannot write '" + path + "': cannot create the temporary file '" + temporary_path +
                  "': " + std::strerror(errno));
    }
    write(stream);
    stream.flush();
    if (!stream) throw Error("cannot write '" + path + "': writing failed (disk full?)");
    stream.close();
    if (stream.fail()) throw Error("cannot write '" + path + "': closing the temporary file failed");
    if (std::rename(temporary_path.c_str(), path.c_str()) != 0) {
      throw Error("cannot write '" + path + "': renaming the temporary file '" + temporary_path +
                  "' onto it failed: " + std::strerror(errno));
    }
  } catch (...) {
    removeQuietly(temporary_path);
    throw;
  }
}

}  // namespace humanfit
