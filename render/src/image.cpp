#include "humanfit/render/image.h"

#include <algorithm>
#include <string>

#include "humanfit/core/error.h"

namespace humanfit {

namespace {
constexpr int kMaxSide = 16384;
}  // namespace

Image::Image(int width, int height, Rgb background) : width_(width), height_(height) {
  if (width < 1 || height < 1 || width > kMaxSide || height > kMaxSide) {
    throw Error("image size " + std::to_string(width) + "x" + std::to_string(height) + " is out of range: each side " +
                "must be 1 to " + std::to_string(kMaxSide) + " pixels");
  }
  pixels_.resize(3 * static_cast<std::size_t>(width) * height);
  for (std::size_t i = 0; i < pixels_.size(); i += 3) {
    pixels_[i] = background.r;
    pixels_[i + 1] = background.g;
    pixels_[i + 2] = background.b;
  }
}

void Image::fillRectangle(int x0, int y0, int w, int h, Rgb colour) {
  const int x_begin = std::max(0, x0), x_end = std::min(width_, x0 + w);
  const int y_begin = std::max(0, y0), y_end = std::min(height_, y0 + h);
  for (int y = y_begin; y < y_end; ++y) {
    for (int x = x_begin; x < x_end; ++x) set(x, y, colour);
  }
}

}  // namespace humanfit
