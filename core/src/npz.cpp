// .npz archives (zip files of .npy members) through libzip; the .npy codec is npy.cpp.

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sys/stat.h>
#include <unistd.h>

#include "humanfit/core/error.h"
#include "humanfit/core/npz.h"
#include "zip_members.h"

namespace humanfit {
namespace {

const std::string kSuffix = ".npy";

using detail::libzipMessage;
using ArchivePointer = detail::ZipArchivePointer;

// A name for the temporary file next to `path`, unique within and across processes.
std::string temporaryPathFor(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
}

// An empty zip archive is only its end-of-central-directory record; libzip writes no file
// at all for an archive without members, so this one is written by hand.
void writeEmptyZip(const std::string& path) {
  std::ofstream stream(path, std::ios::binary | std::ios::trunc);
  const char record[22] = {'P', 'K', 5, 6};
  stream.write(record, sizeof(record));
  stream.close();
  if (!stream) throw Error(path + ": cannot write: " + std::strerror(errno));
}

void writeZip(const std::string& temporary_path, const std::string& path, const std::map<std::string, NpyArray>& arrays,
              bool compress) {
  int error_code = 0;
  ArchivePointer archive(zip_open(temporary_path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error_code));
  if (!archive) throw Error(path + ": cannot create: " + libzipMessage(error_code));

  // libzip reads the buffers at zip_close, so they must outlive the loop.
  std::vector<std::string> encoded;
  encoded.reserve(arrays.size());
  for (const auto& [name, array] : arrays) {
    try {
      encoded.push_back(encodeNpy(array, name));
    } catch (const Error& error) {
      throw Error(path + ": " + error.what());
    }
    const std::string& bytes = encoded.back();
    zip_source_t* source = zip_source_buffer(archive.get(), bytes.data(), bytes.size(), 0);
    if (!source) throw Error(path + ": member '" + name + "': " + zip_strerror(archive.get()));
    const std::string member = name + kSuffix;
    const zip_int64_t index = zip_file_add(archive.get(), member.c_str(), source, ZIP_FL_ENC_UTF_8);
    if (index < 0) {
      zip_source_free(source);
      throw Error(path + ": member '" + name + "': " + zip_strerror(archive.get()));
    }
    if (zip_set_file_compression(archive.get(), static_cast<zip_uint64_t>(index),
                                 compress ? ZIP_CM_DEFLATE : ZIP_CM_STORE, 0) != 0) {
      throw Error(path + ": member '" + name + "': " + zip_strerror(archive.get()));
    }
  }
  // zip_close writes its own temporary next to temporary_path and renames it; on failure
  // it removes that temporary and leaves the archive open for zip_discard.
  if (zip_close(archive.get()) != 0) {
    throw Error(path + ": cannot write: " + zip_strerror(archive.get()));
  }
  archive.release();
}

}  // namespace

std::map<std::string, NpyArray> readNpz(const std::string& path) {
  struct stat file_status;
  if (::stat(path.c_str(), &file_status) != 0) {
    throw Error(path + ": cannot open: " + std::strerror(errno));
  }
  if (S_ISDIR(file_status.st_mode)) throw Error(path + ": is a folder, not an .npz file");
  if (file_status.st_size == 0) throw Error(path + ": is empty, not a zip archive (.npz)");

  int error_code = 0;
  ArchivePointer archive(zip_open(path.c_str(), ZIP_RDONLY, &error_code));
  if (!archive) {
    if (error_code == ZIP_ER_NOZIP) {
      throw Error(path + ": not a zip archive (an .npz file is a zip of .npy arrays)");
    }
    throw Error(path + ": cannot open as a zip archive: " + libzipMessage(error_code));
  }

  std::map<std::string, NpyArray> arrays;
  const zip_int64_t count = zip_get_num_entries(archive.get(), 0);
  for (zip_int64_t i = 0; i < count; ++i) {
    const auto index = static_cast<zip_uint64_t>(i);
    const char* raw_name = zip_get_name(archive.get(), index, ZIP_FL_ENC_GUESS);
    if (!raw_name) throw Error(path + ": cannot read member " + std::to_string(i) + "'s name");
    const std::string name = raw_name;
    if (name.size() <= kSuffix.size() || name.compare(name.size() - kSuffix.size(), kSuffix.size(), kSuffix) != 0) {
      continue;  // folders and non-array members
    }
    const std::string key = name.substr(0, name.size() - kSuffix.size());
    const std::string context = path + ": member '" + key + "'";
    arrays[key] = decodeNpy(detail::readZipMember(archive.get(), index, context), context);
  }
  return arrays;
}

void writeNpz(const std::string& path, const std::map<std::string, NpyArray>& arrays, bool compress) {
  const std::string temporary_path = temporaryPathFor(path);
  try {
    if (arrays.empty()) {
      writeEmptyZip(temporary_path);
    } else {
      writeZip(temporary_path, path, arrays, compress);
    }
    if (std::rename(temporary_path.c_str(), path.c_str()) != 0) {
      throw Error(path + ": cannot replace the file with the finished " + temporary_path + ": " + std::strerror(errno));
    }
  } catch (...) {
    std::remove(temporary_path.c_str());
    throw;
  }
}

}  // namespace humanfit
