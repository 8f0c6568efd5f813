#include "humanfit/core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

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

// Flushes the file or folder `path` from the kernel's cache to the disk (fsync), so that a
// power loss after the rename finds the content and the new name; throws naming `target`.
// A file system that cannot sync a folder (EINVAL) is left as it is.
void syncToDisk(const std::string& path, const std::string& target, bool folder) {
  const int descriptor = ::open(path.c_str(), O_RDONLY | (folder ? O_DIRECTORY : 0));
  if (descriptor < 0) {
    throw Error("cannot write '" + target + "': cannot open '" + path + "' to sync it: " + std::strerror(errno));
  }
  const int result = ::fsync(descriptor);
  const int error = errno;
  ::close(descriptor);
  if (result != 0 && !(folder && error == EINVAL)) {
    throw Error("cannot write '" + target + "': syncing '" + path + "' to the disk failed: " + std::strerror(error));
  }
}

std::string parentFolder(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return parent.empty() ? "." : parent.string();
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
    if (!stream) {
      throw Error("cannot write '" + path + "': writing failed (" + std::strerror(errno) +
                  "; is the disk full or a file-size limit reached?)");
    }
    stream.close();
    if (stream.fail()) throw Error("cannot write '" + path + "': closing the temporary file failed");
    syncToDisk(temporary_path, path, false);
    if (std::rename(temporary_path.c_str(), path.c_str()) != 0) {
      throw Error("cannot write '" + path + "': renaming the temporary file '" + temporary_path +
                  "' onto it failed: " + std::strerror(errno));
    }
    syncToDisk(parentFolder(path), path, true);
  } catch (...) {
    removeQuietly(temporary_path);
    throw;
  }
}

bool isAtomicWriteTemporary(const std::string& name) {
  const std::string marker = ".tmp-";
  const std::size_t at = name.rfind(marker);
  if (at == std::string::npos || at + marker.size() == name.size()) return false;
  for (std::size_t i = at + marker.size(); i < name.size(); ++i) {
    if (!std::isxdigit(static_cast<unsigned char>(name[i])) || std::isupper(static_cast<unsigned char>(name[i]))) {
      return false;
    }
  }
  return true;
}

int removeAtomicWriteLeftovers(const std::string& folder) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (!fs::exists(folder, error)) return 0;
  fs::directory_iterator entries(folder, error);
  if (error) throw Error("cannot list the folder '" + folder + "' to remove unfinished files: " + error.message());
  std::vector<fs::path> leftovers;
  for (const fs::directory_entry& entry : entries) {
    if (isAtomicWriteTemporary(entry.path().filename().string())) leftovers.push_back(entry.path());
  }
  for (const fs::path& leftover : leftovers) {
    fs::remove(leftover, error);
    if (error) throw Error("cannot remove the unfinished file '" + leftover.string() + "': " + error.message());
  }
  return static_cast<int>(leftovers.size());
}

}  // namespace humanfit
