#pragma once
// Internal: reading the members of a zip archive through libzip, shared by the .npz reader
// (npz.cpp) and the 3MF unit lookup of the Assimp reader (assimp_io.cpp).

#include <zip.h>

#include <memory>
#include <string>

namespace humanfit::detail {

// libzip's message for an error code (from zip_open).
std::string libzipMessage(int error_code);

struct ZipArchiveDiscarder {
  void operator()(zip_t* archive) const { zip_discard(archive); }
};
using ZipArchivePointer = std::unique_ptr<zip_t, ZipArchiveDiscarder>;

// The bytes of the member at `index`; `context` begins every message ("a.npz: member 'x'").
std::string readZipMember(zip_t* archive, zip_uint64_t index, const std::string& context);

}  // namespace humanfit::detail
