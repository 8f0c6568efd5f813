#pragma once
// An RGB image in memory: 8 bits per channel, rows top to bottom, pixels left to right.

#include <cstdint>
#include <vector>

namespace humanfit {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb& a, const Rgb& b) { return a.r == b.r && a.g == b.g && a.b == b.b; }
  friend bool operator!=(const Rgb& a, const Rgb& b) { return !(a == b); }
};

class Image {
 public:
  Image() = default;
  // A width by height image filled with `background`. Throws humanfit::Error unless
  // 1 <= width, height <= 16384.
  Image(int width, int height, Rgb background = {255, 255, 255});

  int width() const { return width_; }
  int height() const { return height_; }
  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }
  // Pixel (x, y), x from the left, y from the top; no bounds check.
  Rgb at(int x, int y) const {
    const std::uint8_t* p = &pixels_[3 * (static_cast<std::size_t>(y) * width_ + x)];
    return {p[0], p[1], p[2]};
  }
  void set(int x, int y, Rgb colour) {
    std::uint8_t* p = &pixels_[3 * (static_cast<std::size_t>(y) * width_ + x)];
    p[0] = colour.r;
    p[1] = colour.g;
    p[2] = colour.b;
  }
  // set() for pixels inside the image; others are ignored.
  void setClipped(int x, int y, Rgb colour) {
    if (contains(x, y)) set(x, y, colour);
  }
  // Fills the rectangle [x0, x0 + w) x [y0, y0 + h), clipped to the image.
  void fillRectangle(int x0, int y0, int w, int h, Rgb colour);

  // The pixels as R, G, B bytes, row after row (3 * width * height bytes).
  const std::vector<std::uint8_t>& bytes() const { return pixels_; }
  std::vector<std::uint8_t>& bytes() { return pixels_; }

 private:
  int width_ = 0;
  int height_ = 0;
  std::vector<std::uint8_t> pixels_;
};

}  // namespace humanfit
