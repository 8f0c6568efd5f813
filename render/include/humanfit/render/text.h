#pragma once
// Text in pictures, in a built-in bitmap font (X11 misc-fixed 6x12, public domain): each
// character is a cell of 6 by 12 pixels, drawn `scale` times larger. Printable ASCII only;
// any other byte is drawn as '?'.

#include <string>

#include "humanfit/render/image.h"

namespace humanfit {

constexpr int kTextCellWidth = 6;
constexpr int kTextCellHeight = 12;

// Width in pixels of `text` at `scale` (kTextCellWidth * scale per byte).
int textWidth(const std::string& text, int scale = 1);

// Draws `text` with its cells' top-left corner at (x, y); pixels outside the image are
// skipped. Throws humanfit::Error when scale < 1.
void drawText(Image& image, int x, int y, const std::string& text, Rgb colour, int scale = 1);

// `text` shortened to at most max_width pixels at `scale`, ending in "..." when cut.
std::string textFittingWidth(const std::string& text, int max_width, int scale = 1);

}  // namespace humanfit
