#include "file_reader.h"

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "humanfit/core/error.h"

namespace humanfit::detail {

namespace {
constexpr std::size_t kChunkSize = 1 << 20;
}  // namespace

FileReader::FileReader(const std::string& path) : path_(path) {
  std::error_code status_error;
  const auto status = std::filesystem::status(path, status_error);
  if (!std::filesystem::exists(status)) throw Error("cannot read '" + path + "': the file does not exist");
  if (std::filesystem::is_directory(status)) throw Error("cannot read '" + path + "': it is a folder, not a file");
  stream_.open(path, std::ios::binary);
  if (!stream_) throw Error("cannot read '" + path + "': " + std::strerror(errno));
  buffer_.resize(kChunkSize);
  std::error_code size_error;
  file_size_ = std::filesystem::file_size(path, size_error);
  if (size_error) file_size_ = UINTMAX_MAX;
}

bool FileReader::readMore() {
  if (end_of_file_) return false;
  if (begin_ > 0) {  // keep the unread bytes, at the front
    std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  if (buffer_.size() - end_ < kChunkSize / 2) buffer_.resize(buffer_.size() * 2);
  stream_.read(buffer_.data() + end_, static_cast<std::streamsize>(buffer_.size() - end_));
  const std::size_t count = static_cast<std::size_t>(stream_.gcount());
  if (stream_.bad()) throw Error("cannot read '" + path_ + "': reading failed");
  end_ += count;
  if (count == 0 || stream_.eof()) end_of_file_ = true;
  return count > 0;
}

bool FileReader::nextLine(std::string_view& line) {
  std::size_t searched = 0;  // bytes after begin_ known to hold no '\n'
  while (true) {
    const char* start = buffer_.data() + begin_;
    const void* newline = std::memchr(start + searched, '\n', end_ - begin_ - searched);
    if (newline) {
      const std::size_t length = static_cast<std::size_t>(static_cast<const char*>(newline) - start);
      line = std::string_view(start, length);
      begin_ += length + 1;
      break;
    }
    searched = end_ - begin_;
    if (!readMore()) {
      if (begin_ == end_) return false;
      line = std::string_view(buffer_.data() + begin_, end_ - begin_);  // the last line has no '\n'
      begin_ = end_;
      break;
    }
  }
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  ++line_number_;
  return true;
}

std::size_t FileReader::request(std::size_t count) {
  if (count > buffer_.size()) buffer_.resize(count);
  while (end_ - begin_ < count && readMore()) {
  }
  return std::min(count, end_ - begin_);
}

std::size_t FileReader::skipToEnd() {
  std::size_t count = end_ - begin_;
  begin_ = end_;
  while (readMore()) {
    count += end_ - begin_;
    begin_ = end_;
  }
  return count;
}

}  // namespace humanfit::detail
