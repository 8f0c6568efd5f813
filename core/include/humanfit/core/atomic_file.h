#pragma once
// Writing a file so that it is never left half-written: the content goes to a temporary
// file in the same folder, which is renamed over the target only once it is complete.

#include <functional>
#include <ostream>
#include <string>

namespace humanfit {

// Writes the file `path` atomically.
//
// Inputs:
//   path   file to create or replace
//   write  writes the whole content to the given stream (opened in binary mode)
// Effects: `write` fills a temporary file "<path>.tmp-<random>" in the same folder; after it
// returns and the stream is flushed and closed without error, the temporary file is synced
// to the disk (fsync) and renamed over `path` (an atomic replacement on POSIX file systems),
// and the folder is synced, so that after a kill or a power loss `path` holds either the old
// or the whole new content. If `write` throws, or any write, close, sync or rename fails,
// the temporary file is removed, `path` is left as it was, and the exception propagates (I/O
// failures as humanfit::Error naming the file).
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// True when `name` (a file name, no folder) is one of writeFileAtomically's temporary files:
// it ends in ".tmp-" and one or more lower-case hexadecimal digits.
bool isAtomicWriteTemporary(const std::string& name);

// Removes the temporary files that writeFileAtomically leaves in `folder` (not in its
// subfolders) when its process is killed mid-write, and returns how many it removed.
// Only safe while no other process or thread writes into the folder (a caller holds a lock
// that every writer of the folder takes), since a temporary file being written looks the
// same. A missing folder has none. Throws humanfit::Error naming the file or folder when
// the folder cannot be listed or a leftover cannot be removed.
int removeAtomicWriteLeftovers(const std::string& folder);

}  // namespace humanfit
