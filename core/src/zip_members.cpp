#include "zip_members.h"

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
  std::string bytes(stat.size, '\0');
  zip_uint64_t done = 0;
  while (done < stat.size) {
    const zip_int64_t count = zip_fread(file.get(), &bytes[done], stat.size - done);
    if (count < 0) throw Error(context + ": cannot read the member: " + zip_file_strerror(file.get()));
    if (count == 0) break;
    done += static_cast<zip_uint64_t>(count);
  }
  if (done != stat.size) {
    throw Error(context + ": the member ends after " + std::to_string(done) + " of its " +
                std::to_string(stat.size) + " bytes");
  }
  return bytes;
}

}  // namespace humanfit::detail
