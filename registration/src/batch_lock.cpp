// Folder locks with flock(2) on a lock file inside the folder.

#include "humanfit/registration/batch_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "humanfit/core/error.h"

namespace humanfit {
namespace {

namespace fs = std::filesystem;

std::string lockPath(const std::string& folder) { return (fs::path(folder) / kFolderLockFile).string(); }

// The open lock file of `folder` (created with the folder if missing).
int openLockFile(const std::string& folder) {
  std::error_code error;
  fs::create_directories(folder, error);
  if (error) throw Error("cannot create the folder '" + folder + "': " + error.message());
  const std::string path = lockPath(folder);
  const int descriptor = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (descriptor < 0) throw Error("cannot open the lock file '" + path + "': " + std::strerror(errno));
  return descriptor;
}

// Records this process as the holder (for other processes' messages).
void writeHolder(int descriptor) {
  const std::string pid = std::to_string(::getpid()) + "\n";
  // The pid is for messages only: a failed write leaves "another process" in them.
  if (::ftruncate(descriptor, 0) == 0) {
    const ssize_t written = ::pwrite(descriptor, pid.data(), pid.size(), 0);
    static_cast<void>(written);
  }
}

// flock with `operation`, retried when a signal interrupts it; false when another holder
// has the lock (LOCK_NB only).
bool lockFile(int descriptor, int operation, const std::string& folder) {
  while (::flock(descriptor, operation) != 0) {
    if (errno == EINTR) continue;
    if (errno == EWOULDBLOCK) return false;
    const std::string reason = std::strerror(errno);
    ::close(descriptor);
    throw Error("cannot lock the folder '" + folder + "' (" + lockPath(folder) + "): " + reason);
  }
  return true;
}

}  // namespace

const char* const kFolderLockFile = ".humanfit-lock";

FolderLock FolderLock::acquire(const std::string& folder) {
  const int descriptor = openLockFile(folder);
  lockFile(descriptor, LOCK_EX, folder);
  writeHolder(descriptor);
  return FolderLock(descriptor);
}

std::optional<FolderLock> FolderLock::tryAcquire(const std::string& folder) {
  const int descriptor = openLockFile(folder);
  if (!lockFile(descriptor, LOCK_EX | LOCK_NB, folder)) {
    ::close(descriptor);
    return std::nullopt;
  }
  writeHolder(descriptor);
  return FolderLock(descriptor);
}

FolderLock::FolderLock(FolderLock&& other) noexcept : descriptor_(other.descriptor_) { other.descriptor_ = -1; }

FolderLock& FolderLock::operator=(FolderLock&& other) noexcept {
  if (this != &other) {
    if (descriptor_ >= 0) ::close(descriptor_);
    descriptor_ = other.descriptor_;
    other.descriptor_ = -1;
  }
  return *this;
}

FolderLock::~FolderLock() {
  if (descriptor_ >= 0) ::close(descriptor_);  // closing the only descriptor releases the flock
}

std::string folderLockHolder(const std::string& folder) {
  std::ifstream file(lockPath(folder));
  long long pid = 0;
  if (file >> pid && pid > 0) return "process " + std::to_string(pid);
  return "another process";
}

}  // namespace humanfit
