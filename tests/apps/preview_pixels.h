#pragma once
// Reading the preview.png that `fit` and `register` write, as a person looks at it: six
// columns of equal width (the scan, then the result, from the front, the side and the
// back), the title above and the colour bar below them.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "humanfit/render/png_io.h"

namespace humanfit {

struct PreviewColumnPixels {
  int drawn = 0;                // not the white background
  int bluish = 0, reddish = 0;  // distance colours: blue above red, red above blue (and above the green channel)
  int grey = 0;                 // the scan: equal channels
  int landmark = 0;             // the landmarks' green
};

// Pixels of column `column` (0..5) in the rows from `top` to `bottom` (the panels of the
// default 960 x 440 preview lie in rows 44 to 404, below the title and the labels and
// above the colour bar).
inline PreviewColumnPixels previewColumn(const Image& image, int column, int top, int bottom) {
  PreviewColumnPixels pixels;
  const int width = image.width() / 6;
  for (int y = top; y < bottom; ++y) {
    for (int x = column * width; x < (column + 1) * width; ++x) {
      const Rgb p = image.at(x, y);
      if (p == Rgb{255, 255, 255}) continue;
      ++pixels.drawn;
      pixels.bluish += p.b > p.r && p.b > p.g;
      pixels.reddish += p.r > p.b && p.r > p.g;
      pixels.grey += p.r == p.g && p.g == p.b && p.r > 0;
      pixels.landmark += p == Rgb{0, 200, 0};
    }
  }
  return pixels;
}

// What a good result's preview shows in every view: the scan grey, the result drawn and
// at least `blue_fraction` of its pixels blue (near the scan). Returns the scan panels'
// landmark pixels, front view first.
inline std::vector<int> expectGreyScanAndBlueResult(const Image& image, double blue_fraction) {
  std::vector<int> landmarks;
  for (int view = 0; view < 3; ++view) {
    const PreviewColumnPixels scan = previewColumn(image, 2 * view, 50, 400);
    const PreviewColumnPixels result = previewColumn(image, 2 * view + 1, 50, 400);
    EXPECT_GT(scan.grey, 0.9 * scan.drawn) << "view " << view;
    EXPECT_GT(result.drawn, 3000) << "view " << view;
    EXPECT_GT(result.bluish, blue_fraction * result.drawn) << "view " << view;
    std::printf("preview view %d: %.1f%% of the result blue\n", view,
                100.0 * result.bluish / std::max(1, result.drawn));
    landmarks.push_back(scan.landmark);
  }
  return landmarks;
}

}  // namespace humanfit
