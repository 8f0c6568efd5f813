// PNG through libpng's simplified API (png_image, libpng 1.6), which reports failures in
// png_image::message instead of longjmp.
#include "humanfit/render/png_io.h"

#include <png.h>

#include <cstring>
#include <fstream>
#include <iterator>

#include "humanfit/core/atomic_file.h"
#include "humanfit/core/error.h"

namespace humanfit {

std::vector<std::uint8_t> encodePng(const Image& image) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width());
  png.height = static_cast<png_uint_32>(image.height());
  png.format = PNG_FORMAT_RGB;
  const png_int_32 row_stride = 3 * image.width();
  png_alloc_size_t size = 0;
  // The first call measures, the second writes.
  if (!png_image_write_to_memory(&png, nullptr, &size, 0, image.bytes().data(), row_stride, nullptr)) {
    throw Error(std::string("PNG encoding failed: ") + png.message);
  }
  std::vector<std::uint8_t> bytes(size);
  if (!png_image_write_to_memory(&png, bytes.data(), &size, 0, image.bytes().data(), row_stride, nullptr)) {
    throw Error(std::string("PNG encoding failed: ") + png.message);
  }
  bytes.resize(size);
  return bytes;
}

std::size_t writePng(const Image& image, const std::string& path) {
  const std::vector<std::uint8_t> bytes = encodePng(image);
  writeFileAtomically(path, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  });
  return bytes.size();
}

Image decodePng(const std::vector<std::uint8_t>& bytes, const std::string& name) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&png, bytes.data(), bytes.size())) {
    throw Error(name + ": not a readable PNG: " + png.message);
  }
  png.format = PNG_FORMAT_RGB;
  Image image;
  try {
    image = Image(static_cast<int>(png.width), static_cast<int>(png.height));
  } catch (const Error& error) {
    png_image_free(&png);
    throw Error(name + ": " + error.what());
  }
  const png_color black = {0, 0, 0};
  if (!png_image_finish_read(&png, &black, image.bytes().data(), 3 * image.width(), nullptr)) {
    const std::string message = png.message;
    png_image_free(&png);
    throw Error(name + ": the PNG data is damaged: " + message);
  }
  return image;
}

Image readPng(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw Error("cannot read '" + path + "': no such file or not readable");
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  return decodePng(bytes, "'" + path + "'");
}

}  // namespace humanfit
