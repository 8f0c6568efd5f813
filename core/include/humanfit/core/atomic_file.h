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
// returns and the stream is flushed and closed without error, the temporary file is renamed
// over `path` (an atomic replacement on POSIX file systems). If `write` throws, or any
// write, close or rename fails, the temporary file is removed, `path` is left as it was,
// and the exception propagates (I/O failures as humanfit::Error naming the file).
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

}  // namespace humanfit
