#include "zip_members.h"

#include <algorithm>

#include "humanfit/core/error.h"

namespace humanfit::detail {
namespace {

struct MemberCloser {
  void operator()(zip_file_t* file) const { zip_fclose(file); }
};

}  // namespace

std::string libzipMessage(int error_code) {
  zip_error_t error;
  zip_error_init_with_code(&error, error_code);
  std::string message = zip_error_strerror(&error);
  zip_error_fini(&error);
  return message;
}

std::string readZipMember(zip_t* archive, zip_uint64_t index, const std::string& context) {
  zip_stat_t stat;
  zip_stat_init(&stat);
  if (zip_stat_index(archive, index, 0, &stat) != 0 || !(stat.valid & ZIP_STAT_SIZE)) {
    throw Error(context + ": cannot read the member's size: " + zip_strerror(archive));
  }
  std::unique_ptr<zip_file_t, MemberCloser> file(zip_fopen_index(archive, index, 0));
  if (!file) throw Error(context + ": cannot open the member: " + zip_strerror(archive));
  // The size in the archive's directory is a claim: memory grows with the bytes the member
  // really holds, so a directory that declares billions of bytes allocates nothing for them.
  constexpr std::size_t kPiece = 1 << 16;
  std::string bytes;
  bytes.reserve(static_cast<std::size_t>(std::min<zip_uint64_t>(stat.size, kPiece)));
  char piece[kPiece];
  for (;;) {
    const zip_int64_t count = zip_fread(file.get(), piece, kPiece);
    if (count < 0) throw Error(context + ": cannot read the member: " + zip_file_strerror(file.get()));
    if (count == 0) break;
    if (bytes.size() + static_cast<zip_uint64_t>(count) > stat.size) {
      throw Error(context + ": the member holds more than the " + std::to_string(stat.size) +
                  " bytes the archive's directory declares");
    }
    bytes.append(piece, static_cast<std::size_t>(count));
  }
  if (bytes.size() != stat.size) {
    throw Error(context + ": the member ends after " + std::to_string(bytes.size()) + " of its " +
                std::to_string(stat.size) + " bytes");
  }
  return bytes;
}

}  // namespace humanfit::detail
