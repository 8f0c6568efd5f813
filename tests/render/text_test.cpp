// The built-in font: glyphs land in their cells at the given scale, and long text is cut
// with "..." to a width.
#include "humanfit/render/text.h"

#include <gtest/gtest.h>

namespace humanfit {
namespace {

const Rgb kInk = {0, 0, 0};

// The ink pixels of `text` drawn at (2, 3) on a white image.
std::vector<std::pair<int, int>> inkOf(const std::string& text, int scale) {
  Image image(80, 40);
  drawText(image, 2, 3, text, kInk, scale);
  std::vector<std::pair<int, int>> ink;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      if (image.at(x, y) == kInk) ink.push_back({x, y});
    }
  }
  return ink;
}

TEST(Text, GlyphsLandInTheirCells) {
  // '|' is one column of its cell; the font's cells are 6 by 12.
  const auto bar = inkOf("|", 1);
  ASSERT_FALSE(bar.empty());
  for (const auto& [x, y] : bar) {
    EXPECT_EQ(x, bar.front().first);
    EXPECT_GE(y, 3);
    EXPECT_LT(y, 3 + 12);
  }
  EXPECT_GE(bar.size(), 7u);
  // The second character starts one cell (6 pixels, 12 at scale 2) to the right.
  const auto two = inkOf(" |", 2);
  ASSERT_FALSE(two.empty());
  EXPECT_EQ(two.front().first, 2 + 12 + 2 * (bar.front().first - 2));
  EXPECT_EQ(two.size(), 4 * bar.size());
  EXPECT_TRUE(inkOf(" ", 1).empty());
  EXPECT_EQ(inkOf("\x01", 1), inkOf("?", 1));  // unprintable bytes draw as '?'
  EXPECT_EQ(textWidth("abc", 2), 36);
}

TEST(Text, LongTextIsCutToTheWidth) {
  EXPECT_EQ(textFittingWidth("short", 30), "short");
  EXPECT_EQ(textFittingWidth("a longer line", 42), "a lo...");
  EXPECT_EQ(textFittingWidth("a longer line", 42, 2), "...");
}

}  // namespace
}  // namespace humanfit
