#pragma once
// PNG files of RGB images, through libpng (8 bits per channel, no alpha).

#include <cstdint>
#include <string>
#include <vector>

#include "humanfit/render/image.h"

namespace humanfit {

// The PNG file's bytes for `image`. Throws humanfit::Error when libpng fails.
std::vector<std::uint8_t> encodePng(const Image& image);

// Writes `image` to `path` as PNG, atomically (core/atomic_file.h), and returns the file's
// size in bytes. Throws humanfit::Error naming the file when it cannot be written.
std::size_t writePng(const Image& image, const std::string& path);

// Decodes PNG bytes of any colour type and bit depth into RGB (alpha composed over black,
// 16-bit channels reduced to 8). `name` names the data in error messages.
// Throws humanfit::Error with libpng's reason when the data is not a valid PNG.
Image decodePng(const std::vector<std::uint8_t>& bytes, const std::string& name = "PNG data");

// Reads the PNG file at `path` (decodePng). Throws humanfit::Error naming the file when
// it cannot be read or is not a valid PNG.
Image readPng(const std::string& path);

}  // namespace humanfit
