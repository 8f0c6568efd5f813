// Pictures decoded back from PNG: the stated size; the default body's silhouette in each
// view covers the pixels whose rays hit it (core/ray_cast.h, an independent test of
// coverage), a wider share from the front than from the side; the colour bar's ends have
// the end colours; the title is drawn in its band; sizes too small are refused.
#include "humanfit/render/picture.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "humanfit/core/ray_cast.h"
#include "humanfit/render/png_io.h"
#include "spectral/test_meshes.h"
#include "test_support/default_model_body.h"
#include "test_support/default_model_test.h"
#include "test_support/error_message.h"
#include "test_support/temporary_directory.h"

namespace humanfit {
namespace {

const Rgb kWhite = {255, 255, 255};

PictureSpec bodyPicture(const std::vector<ViewDirection>& views) {
  PictureSpec spec;
  spec.width = 480;
  spec.height = 260;
  spec.title = "default body, rest pose";
  PictureShape body;
  body.geometry.vertices = testing::defaultModel().template_vertices;
  body.geometry.faces = testing::defaultModel().faces;
  spec.shapes = {body};
  for (ViewDirection view : views) spec.panels.push_back({view, {0}, {}, viewDirectionName(view)});
  return spec;
}

// The picture written to a PNG file and read back.
Image writtenAndRead(const Picture& picture) {
  testing::TemporaryDirectory folder("humanfit_picture");
  writePng(picture.image, folder.file("picture.png"));
  return readPng(folder.file("picture.png"));
}

TEST(Picture, TheBodysSilhouetteCoversThePixelsWhoseRaysHitIt) {
  HUMANFIT_SKIP_WITHOUT_DEFAULT_MODEL();
  const std::vector<ViewDirection> views = {ViewDirection::Front, ViewDirection::Side, ViewDirection::Back,
                                            ViewDirection::Top};
  const PictureSpec spec = bodyPicture(views);
  const Picture picture = renderPicture(spec);
  const Image image = writtenAndRead(picture);
  ASSERT_EQ(image.width(), 480);
  ASSERT_EQ(image.height(), 260);
  ASSERT_EQ(picture.panels.size(), views.size());
  const MeshRayCaster caster(spec.shapes[0].geometry);
  std::vector<double> fractions;
  for (std::size_t p = 0; p < views.size(); ++p) {
    const Viewport& viewport = picture.panels[p].viewport;
    int drawn = 0, hit = 0, disagree = 0;
    for (int y = viewport.y; y < viewport.y + viewport.height; ++y) {
      for (int x = viewport.x; x < viewport.x + viewport.width; ++x) {
        Eigen::Vector3d origin, direction;
        picture.panels[p].camera.pixelRay(x + 0.5, y + 0.5, origin, direction);
        const bool is_hit = caster.firstHit(origin - 10.0 * direction, direction).hit();
        const bool is_drawn = image.at(x, y) != kWhite;
        drawn += is_drawn;
        hit += is_hit;
        disagree += is_drawn != is_hit;
      }
    }
    const double fraction = static_cast<double>(drawn) / (viewport.width * viewport.height);
    fractions.push_back(fraction);
    std::printf("%s: silhouette %.1f%% of %dx%d pixels, %d of %d differ from the rays\n",
                viewDirectionName(views[p]).c_str(), 100 * fraction, viewport.width, viewport.height, disagree, hit);
    EXPECT_GT(hit, 1000) << viewDirectionName(views[p]);
    EXPECT_LE(disagree, hit / 200) << viewDirectionName(views[p]);  // pixel centres on an edge may go either way
  }
  // The A-pose's arms and legs spread sideways: more of the front view than of the side.
  EXPECT_GT(fractions[0], 1.4 * fractions[1]);
  EXPECT_NEAR(fractions[0], fractions[2], 0.02);  // front and back: the same outline, mirrored
}

TEST(Picture, TheColourBarsEndsHaveTheEndColoursAndTheTitleItsBand) {
  PictureSpec spec;
  spec.width = 300;
  spec.height = 160;
  spec.title = "a title";
  PictureShape ball;
  ball.geometry = test::icosphere(2);
  spec.shapes = {ball};
  spec.panels = {{ViewDirection::Front, {0}, {}, "front"}};
  spec.color_bar = ColorBar{10.0, "mm", "distance"};
  const Picture picture = renderPicture(spec);
  const Image image = writtenAndRead(picture);
  ASSERT_TRUE(picture.color_bar.has_value());
  const Viewport bar = *picture.color_bar;
  ASSERT_GT(bar.width, 100);
  const int row = bar.y + bar.height / 2;
  EXPECT_EQ(image.at(bar.x, row), (Rgb{0, 0, 255}));
  EXPECT_EQ(image.at(bar.x + bar.width - 1, row), (Rgb{255, 0, 0}));
  const Rgb middle = image.at(bar.x + (bar.width - 1) / 2, row);
  EXPECT_NEAR(middle.r, 127, 2);
  EXPECT_NEAR(middle.b, 127, 2);
  EXPECT_NE(image.at(bar.x - 1, row), (Rgb{0, 0, 255}));  // the bar starts where stated
  // The labels below the bar and the title above the panel are drawn in black and grey.
  int title_ink = 0, label_ink = 0;
  for (int y = 0; y < picture.title.height; ++y) {
    for (int x = 0; x < spec.width; ++x) title_ink += image.at(x, y) == (Rgb{0, 0, 0});
  }
  for (int y = bar.y + bar.height; y < spec.height; ++y) {
    for (int x = bar.x; x < bar.x + bar.width; ++x) label_ink += image.at(x, y) != kWhite;
  }
  EXPECT_GT(title_ink, 20);
  EXPECT_GT(label_ink, 20);
  EXPECT_LT(picture.title.height, picture.panels[0].viewport.y);
}

TEST(Picture, PanelsShareOneScaleSoEqualShapesDrawEqual) {
  PictureSpec spec;
  spec.width = 400;
  spec.height = 200;
  PictureShape small, large;
  small.geometry = test::icosphere(3);
  large.geometry = test::icosphere(3);
  large.geometry.vertices *= 2.0;
  spec.shapes = {small, large};
  spec.panels = {{ViewDirection::Front, {0}, {}, ""}, {ViewDirection::Front, {1}, {}, ""}};
  const Picture picture = renderPicture(spec);
  ASSERT_EQ(picture.panels.size(), 2u);
  EXPECT_DOUBLE_EQ(picture.panels[0].camera.pixels_per_unit, picture.panels[1].camera.pixels_per_unit);
  int counts[2] = {0, 0};
  for (int p = 0; p < 2; ++p) {
    const Viewport& viewport = picture.panels[p].viewport;
    for (int y = viewport.y; y < viewport.y + viewport.height; ++y) {
      for (int x = viewport.x; x < viewport.x + viewport.width; ++x) counts[p] += picture.image.at(x, y) != kWhite;
    }
  }
  EXPECT_NEAR(static_cast<double>(counts[1]) / counts[0], 4.0, 0.15);  // twice the radius, four times the area
}

TEST(Picture, RefusesPicturesTooSmallAndPanelsWithoutShapes) {
  HUMANFIT_SKIP_WITHOUT_DEFAULT_MODEL();
  PictureSpec spec = bodyPicture({ViewDirection::Front, ViewDirection::Side});
  spec.width = 30;
  spec.height = 30;
  EXPECT_THAT(testing::errorMessage([&] { renderPicture(spec); }),
              ::testing::HasSubstr("a picture of 30x30 pixels is too small for 2 panels with a title: make it at "
                                   "least 24x"));
  spec = bodyPicture({ViewDirection::Front});
  spec.panels[0].shapes = {1};
  EXPECT_THAT(testing::errorMessage([&] { renderPicture(spec); }),
              ::testing::HasSubstr("picture panel 0 names shape 1 of 1"));
  spec.panels.clear();
  EXPECT_THAT(testing::errorMessage([&] { renderPicture(spec); }), ::testing::HasSubstr("at least one panel"));
}

}  // namespace
}  // namespace humanfit
