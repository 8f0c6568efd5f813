// The preview of a fit: the scan and the result side by side per view, the result coloured
// blue where it lies on the scan and red where it is 1 cm or more away, landmarks marked
// (filled where the scan does not hide them).
#include "humanfit/render/preview.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "humanfit/render/png_io.h"
#include "spectral/test_meshes.h"
#include "test_support/error_message.h"

namespace humanfit {
namespace {

const Rgb kWhite = {255, 255, 255};

// A ball of 10 cm radius: the scan as a cloud of its vertices, the result the same ball
// whose left half (+X) is 2 cm off the scan and whose right half lies on it.
PreviewInput ballPreview() {
  PreviewInput input;
  TriangleMesh ball = test::icosphere(4);
  ball.vertices *= 0.1;
  input.scan.vertices = ball.vertices;
  input.result = ball;
  input.result_distances.resize(ball.numVertices());
  for (int v = 0; v < ball.numVertices(); ++v) input.result_distances[v] = ball.vertices(v, 0) > 0 ? 0.02 : 0.0;
  input.landmarks = {Eigen::Vector3d(0, 0, 0.1), Eigen::Vector3d(0, 0, -0.1)};  // its front and its back
  input.title = "ok: mean 1.0 mm, p95 2.0 mm";
  return input;
}

// Pixels of the panel's drawing area that are pure red, pure blue, or landmark green.
struct PanelCounts {
  int red = 0, blue = 0, green = 0, drawn = 0;
};
PanelCounts countPanel(const Image& image, const Viewport& viewport) {
  PanelCounts counts;
  for (int y = viewport.y; y < viewport.y + viewport.height; ++y) {
    for (int x = viewport.x; x < viewport.x + viewport.width; ++x) {
      const Rgb pixel = image.at(x, y);
      counts.drawn += pixel != kWhite;
      counts.red += pixel.r > 0 && pixel.g == 0 && pixel.b == 0;
      counts.blue += pixel.b > 0 && pixel.r == 0 && pixel.g == 0;
      counts.green += pixel == (Rgb{0, 200, 0});
    }
  }
  return counts;
}

TEST(Preview, ShowsScanAndResultPerViewWithTheResultColouredByDistance) {
  PreviewOptions options;
  options.width = 600;
  options.height = 240;
  const Picture picture = renderPreview(ballPreview(), options);
  const Image image = decodePng(encodePng(picture.image));
  ASSERT_EQ(image.width(), 600);
  ASSERT_EQ(image.height(), 240);
  ASSERT_EQ(picture.panels.size(), 6u);  // scan and result from the front, the side and the back
  for (int view = 0; view < 3; ++view) {
    const PanelCounts scan = countPanel(image, picture.panels[2 * view].viewport);
    const PanelCounts result = countPanel(image, picture.panels[2 * view + 1].viewport);
    EXPECT_EQ(scan.red + scan.blue, 0) << view;  // the scan is grey
    EXPECT_GT(scan.drawn, 1000) << view;
    // The same ball; the cloud's discs reach past its outline by their radius (4 pixels).
    EXPECT_GT(result.drawn, 0.75 * scan.drawn) << view;
    EXPECT_LE(result.drawn, scan.drawn) << view;
    if (view == 1) {
      // From the side (its left, +X, toward the viewer) only the far half is seen: red.
      EXPECT_GT(result.red, 0.9 * result.drawn);
    } else {
      EXPECT_NEAR(result.red, result.blue, 0.1 * result.drawn) << view;
    }
  }
  // From the front the left half (+X) is on the picture's right: red there, blue on the left.
  const Viewport front = picture.panels[1].viewport;
  const int row = front.y + front.height / 2;
  const Rgb right = image.at(front.x + front.width / 2 + 20, row), left = image.at(front.x + front.width / 2 - 20, row);
  EXPECT_TRUE(right.r > 0 && right.b == 0) << int(right.r) << " " << int(right.b);
  EXPECT_TRUE(left.b > 0 && left.r == 0) << int(left.r) << " " << int(left.b);
  // The landmark on the front shows in the front view and the one on the back in the back
  // view; from the side both are at the rim, and the result panels carry none.
  EXPECT_GT(countPanel(image, picture.panels[0].viewport).green, 10);
  EXPECT_GT(countPanel(image, picture.panels[4].viewport).green, 10);
  EXPECT_EQ(countPanel(image, picture.panels[1].viewport).green, 0);
  ASSERT_TRUE(picture.color_bar.has_value());
  EXPECT_EQ(image.at(picture.color_bar->x, picture.color_bar->y), (Rgb{0, 0, 255}));
}

TEST(Preview, RefusesDistancesThatDoNotMatchTheResult) {
  PreviewInput input = ballPreview();
  input.result_distances.resize(5);
  EXPECT_THAT(testing::errorMessage([&] { renderPreview(input); }),
              ::testing::HasSubstr("preview: 5 distances for a result of 2562 vertices"));
}

}  // namespace
}  // namespace humanfit
