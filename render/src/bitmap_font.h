#pragma once
// The built-in bitmap font of the picture text (text.h): fixed cells of 6 by 12 pixels.

#include <cstdint>

namespace humanfit::bitmap_font {

constexpr int kGlyphWidth = 6;
constexpr int kGlyphHeight = 12;
constexpr int kFirstCharacter = 32;  // ' '
constexpr int kGlyphCount = 95;      // ' ' to '~'

// kGlyphs[c - kFirstCharacter][row]: bit (kGlyphWidth - 1 - column) set where the glyph of
// character c has ink at (column, row).
extern const std::uint8_t kGlyphs[kGlyphCount][kGlyphHeight];

}  // namespace humanfit::bitmap_font
