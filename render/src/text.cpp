#include "humanfit/render/text.h"

#include <algorithm>

#include "bitmap_font.h"
#include "humanfit/core/error.h"

namespace humanfit {

int textWidth(const std::string& text, int scale) { return kTextCellWidth * scale * static_cast<int>(text.size()); }

void drawText(Image& image, int x, int y, const std::string& text, Rgb colour, int scale) {
  if (scale < 1) throw Error("text scale must be at least 1, got " + std::to_string(scale));
  using namespace bitmap_font;
  static_assert(kGlyphWidth == kTextCellWidth && kGlyphHeight == kTextCellHeight, "text cells are the font's");
  for (std::size_t i = 0; i < text.size(); ++i) {
    int code = static_cast<unsigned char>(text[i]);
    if (code < kFirstCharacter || code >= kFirstCharacter + kGlyphCount) code = '?';
    const std::uint8_t* rows = kGlyphs[code - kFirstCharacter];
    const int cell_x = x + static_cast<int>(i) * kGlyphWidth * scale;
    for (int row = 0; row < kGlyphHeight; ++row) {
      for (int column = 0; column < kGlyphWidth; ++column) {
        if (!(rows[row] & (1u << (kGlyphWidth - 1 - column)))) continue;
        image.fillRectangle(cell_x + column * scale, y + row * scale, scale, scale, colour);
      }
    }
  }
}

std::string textFittingWidth(const std::string& text, int max_width, int scale) {
  if (textWidth(text, scale) <= max_width) return text;
  const int cells = max_width / (kTextCellWidth * scale);
  if (cells <= 3) return std::string(static_cast<std::size_t>(std::max(cells, 0)), '.');
  return text.substr(0, static_cast<std::size_t>(cells - 3)) + "...";
}

}  // namespace humanfit
