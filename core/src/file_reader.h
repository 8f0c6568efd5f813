#pragma once
// Internal: reads a file in chunks through one reusable buffer, as lines (text formats) or
// as byte blocks (binary PLY bodies), so that large files are never held in memory whole.

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace humanfit::detail {

class FileReader {
 public:
  // Opens `path`; throws humanfit::Error when it does not exist, is a folder or cannot be
  // opened.
  explicit FileReader(const std::string& path);

  // Text: sets `line` to the next line (without its '\n' and a trailing '\r') and returns
  // true, or returns false at the end of the file. `line` stays valid until the next call.
  bool nextLine(std::string_view& line);
  // The 1-based number of the line last returned by nextLine().
  int lineNumber() const { return line_number_; }

  // Binary: makes up to `count` bytes available at data() and returns how many are (fewer
  // than `count` only at the end of the file). The bytes stay valid until the next call.
  std::size_t request(std::size_t count);
  const char* data() const { return buffer_.data() + begin_; }
  // Marks `count` of the available bytes as read.
  void consume(std::size_t count) { begin_ += count; }
  // Reads to the end and returns how many bytes were left.
  std::size_t skipToEnd();

  // The size of the file in bytes, to bound what a header may ask to allocate.
  std::uintmax_t fileSize() const { return file_size_; }

 private:
  // Reads more of the file after the bytes already buffered; false at the end of the file.
  bool readMore();

  std::string path_;
  std::ifstream stream_;
  std::vector<char> buffer_;
  std::size_t begin_ = 0;  // first unread byte in buffer_
  std::size_t end_ = 0;    // one past the last buffered byte
  bool end_of_file_ = false;
  std::uintmax_t file_size_ = 0;
  int line_number_ = 0;
};

}  // namespace humanfit::detail
