#pragma once
// The lock that keeps two batch processes writing the same OUTDIR (the same shard started
// twice by mistake, say) out of one folder at a time: flock(2) on FOLDER/.humanfit-lock.
// The kernel drops the lock when its holder exits for any reason, SIGKILL included, so a
// killed run never leaves a folder locked. The file holds the holder's process id, for
// messages; it is never removed (a process waiting on a removed lock file would hold a lock
// that a third process no longer sees).
//
// flock works between processes of one machine and, on Linux, on NFS (as a lock over the
// whole file); a file system that refuses locks makes taking one throw. Two threads of one
// process each taking the lock of one folder exclude each other like two processes.

#include <optional>
#include <string>

namespace humanfit {

// The name of the lock file inside a locked folder.
extern const char* const kFolderLockFile;

class FolderLock {
 public:
  // Creates `folder` if needed and waits until its lock is free.
  // Throws humanfit::Error naming the folder when it or its lock file cannot be created or
  // locked.
  static FolderLock acquire(const std::string& folder);

  // As acquire, but returns nothing at once when another holder has the lock.
  static std::optional<FolderLock> tryAcquire(const std::string& folder);

  FolderLock(FolderLock&& other) noexcept;
  FolderLock& operator=(FolderLock&& other) noexcept;
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  ~FolderLock();  // releases the lock

 private:
  explicit FolderLock(int descriptor) : descriptor_(descriptor) {}
  int descriptor_ = -1;
};

// "process 1234": the process that last took the lock of `folder`, as its lock file says;
// "another process" when the file cannot be read.
std::string folderLockHolder(const std::string& folder);

}  // namespace humanfit
