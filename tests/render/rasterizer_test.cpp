// The rasteriser on spheres whose pictures are known: a red sphere covers the disc it
// projects to and renders red there; the z-buffer shows the nearer of two spheres whatever
// the drawing order; Phong shading is brightest where the normal faces the light; points
// are discs at their depth; markers behind surfaces are drawn hollow.
#include "humanfit/render/rasterizer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "humanfit/render/png_io.h"
#include "spectral/test_meshes.h"
#include "test_support/error_message.h"

namespace humanfit {
namespace {

const Rgb kWhite = {255, 255, 255};
const Rgb kRed = {255, 0, 0};
const Rgb kBlue = {0, 0, 255};

TriangleMesh sphere(double radius, const Eigen::Vector3d& centre) {
  TriangleMesh mesh = test::icosphere(4);  // 2562 vertices
  mesh.vertices = (mesh.vertices * radius).rowwise() + centre.transpose();
  return mesh;
}

// A front camera of 100 pixels per unit, the world origin at the centre of a 200 x 200 image.
OrthographicCamera frontCamera() {
  OrthographicCamera camera;
  camera.rotation = viewRotation(ViewDirection::Front, ViewFrame());
  camera.pixel_x = camera.pixel_y = 100;
  camera.pixels_per_unit = 100;
  return camera;
}

// The image through PNG and back, as a file reader would see it.
Image throughPng(const Image& image) { return decodePng(encodePng(image)); }

TEST(Rasterizer, ARedSphereRendersRedOverTheDiscItProjectsTo) {
  Image image(200, 200, kWhite);
  DepthCanvas canvas(image, {0, 0, 200, 200});
  canvas.drawMesh(frontCamera(), sphere(0.6, Eigen::Vector3d::Zero()), kRed, Shading::Phong);
  const Image decoded = throughPng(image);
  ASSERT_EQ(decoded.width(), 200);
  ASSERT_EQ(decoded.height(), 200);
  int inside = 0, covered_inside = 0, covered_outside = 0, red = 0;
  for (int y = 0; y < 200; ++y) {
    for (int x = 0; x < 200; ++x) {
      const double r = std::hypot(x + 0.5 - 100, y + 0.5 - 100);
      const Rgb pixel = decoded.at(x, y);
      const bool covered = pixel != kWhite;
      // The icosphere's polygon lies inside the circle and within 0.2% of its radius of it.
      if (r < 59.5) {
        ++inside;
        covered_inside += covered;
      } else if (r > 60.5) {
        covered_outside += covered;
      }
      if (covered) red += pixel.g == 0 && pixel.b == 0 && pixel.r >= std::floor(255 * kAmbientLight);
      EXPECT_EQ(covered, canvas.covered(x, y)) << x << ", " << y;
    }
  }
  EXPECT_EQ(covered_inside, inside);
  EXPECT_EQ(covered_outside, 0);
  int covered = 0;
  for (int y = 0; y < 200; ++y) {
    for (int x = 0; x < 200; ++x) covered += decoded.at(x, y) != kWhite;
  }
  EXPECT_EQ(red, covered);  // every covered pixel is a shade of pure red
  EXPECT_NEAR(covered, M_PI * 60 * 60, 0.01 * M_PI * 60 * 60);
}

TEST(Rasterizer, TheDepthBufferShowsTheNearerSphereWhateverTheDrawingOrder) {
  // A red sphere in front (+Z, toward the front camera) of a larger blue one.
  const TriangleMesh near = sphere(0.4, Eigen::Vector3d(0, 0, 0.5));
  const TriangleMesh far = sphere(0.8, Eigen::Vector3d(0, 0, -0.5));
  for (bool red_first : {true, false}) {
    Image image(200, 200, kWhite);
    DepthCanvas canvas(image, {0, 0, 200, 200});
    if (red_first) canvas.drawMesh(frontCamera(), near, kRed, Shading::Flat);
    canvas.drawMesh(frontCamera(), far, kBlue, Shading::Flat);
    if (!red_first) canvas.drawMesh(frontCamera(), near, kRed, Shading::Flat);
    const Image decoded = throughPng(image);
    for (const auto& [x, y] : {std::pair{100, 100}, {80, 110}, {125, 90}}) {  // within 40 px of the centre
      const Rgb pixel = decoded.at(x, y);
      EXPECT_TRUE(pixel.r > 0 && pixel.g == 0 && pixel.b == 0)
          << "red first: " << red_first << " at " << x << ", " << y;
    }
    for (const auto& [x, y] : {std::pair{100, 40}, {160, 100}, {50, 150}}) {  // 50-70 px out: the blue one alone
      const Rgb pixel = decoded.at(x, y);
      EXPECT_TRUE(pixel.b > 0 && pixel.r == 0 && pixel.g == 0)
          << "red first: " << red_first << " at " << x << ", " << y;
    }
  }
  // From the back the blue sphere is the nearer and hides the red one.
  OrthographicCamera back = frontCamera();
  back.rotation = viewRotation(ViewDirection::Back, ViewFrame());
  Image image(200, 200, kWhite);
  DepthCanvas canvas(image, {0, 0, 200, 200});
  canvas.drawMesh(back, near, kRed, Shading::Flat);
  canvas.drawMesh(back, far, kBlue, Shading::Flat);
  int red = 0;
  for (int y = 0; y < 200; ++y) {
    for (int x = 0; x < 200; ++x) red += image.at(x, y).r > 0 && image.at(x, y).g == 0;
  }
  EXPECT_EQ(red, 0);
}

TEST(Rasterizer, PhongShadingIsBrightestWhereTheNormalFacesTheLight) {
  Image image(200, 200, kWhite);
  DepthCanvas canvas(image, {0, 0, 200, 200});
  const Rgb grey = {200, 200, 200};
  canvas.drawMesh(frontCamera(), sphere(0.8, Eigen::Vector3d::Zero()), grey, Shading::Phong);
  int best = -1;
  for (int y = 0; y < 200; ++y) {
    for (int x = 0; x < 200; ++x) {
      if (canvas.covered(x, y)) best = std::max(best, int(image.at(x, y).r));
    }
  }
  // The brightest pixels (a small disc where the shade rounds to full) centre where the
  // unit sphere's normal equals the light direction: centre + 80 * (lx, -ly) pixels.
  double sum_x = 0, sum_y = 0;
  int count = 0;
  for (int y = 0; y < 200; ++y) {
    for (int x = 0; x < 200; ++x) {
      if (!canvas.covered(x, y) || image.at(x, y).r != best) continue;
      sum_x += x + 0.5;
      sum_y += y + 0.5;
      ++count;
    }
  }
  const Eigen::Vector3d light = headlightDirection();
  EXPECT_NEAR(sum_x / count, 100 + 80 * light.x(), 2.0);
  EXPECT_NEAR(sum_y / count, 100 - 80 * light.y(), 2.0);
  EXPECT_EQ(best, 200);  // the full colour there
  // At the rim the normal turns away from the light: little more than the ambient share.
  EXPECT_LT(image.at(100 + 79, 100).r, 200 * 0.75);
}

TEST(Rasterizer, PointsAreDiscsAtTheirOwnDepthAndMarkersBehindSurfacesAreHollow) {
  Image image(200, 200, kWhite);
  DepthCanvas canvas(image, {0, 0, 200, 200});
  canvas.drawMesh(frontCamera(), sphere(0.5, Eigen::Vector3d::Zero()), kBlue, Shading::Flat);
  TriangleMesh points;
  points.vertices.resize(2, 3);
  points.vertices << -0.3, 0.0, 1.0,  // in front of the sphere
      0.3, 0.0, -1.0;                 // behind it
  canvas.drawPoints(frontCamera(), points, kRed, 3.0);
  // The front point: a disc of radius 3 around pixel (70, 100) in red (unlit: 0.85 of it).
  EXPECT_EQ(image.at(70, 100), (Rgb{217, 0, 0}));
  EXPECT_EQ(image.at(72, 100), (Rgb{217, 0, 0}));
  EXPECT_NE(image.at(74, 100), (Rgb{217, 0, 0}));
  // The point behind is hidden.
  EXPECT_EQ(image.at(130, 100).r, 0);
  // A marker on the sphere's front is filled, one on its back hollow.
  canvas.drawMarker(frontCamera(), Eigen::Vector3d(0, 0.3, 0.4), {0, 200, 0}, 2, 0.02);
  canvas.drawMarker(frontCamera(), Eigen::Vector3d(0, -0.3, -0.4), {0, 200, 0}, 2, 0.02);
  EXPECT_EQ(image.at(100, 70), (Rgb{0, 200, 0}));
  EXPECT_EQ(image.at(100 + 1, 70), (Rgb{0, 200, 0}));
  EXPECT_EQ(image.at(100 + 3, 70), (Rgb{0, 0, 0}));  // its outline
  EXPECT_NE(image.at(100, 130), (Rgb{0, 200, 0}));
  EXPECT_NE(image.at(100 + 1, 130), (Rgb{0, 200, 0}));
  EXPECT_EQ(image.at(100 + 2, 130), (Rgb{0, 200, 0}));  // the hollow marker's edge
  EXPECT_EQ(image.at(100 + 3, 130), (Rgb{0, 0, 0}));
}

TEST(Rasterizer, RefusesViewportsOutsideTheImageAndMalformedShapes) {
  Image image(50, 40);
  EXPECT_THAT(testing::errorMessage([&] {
                DepthCanvas(image, {10, 0, 50, 40});
              }),
              ::testing::HasSubstr("outside the 50x40 image"));
  DepthCanvas canvas(image, {0, 0, 50, 40});
  TriangleMesh mesh = sphere(0.1, Eigen::Vector3d::Zero());
  mesh.faces(3, 1) = mesh.numVertices();
  EXPECT_THAT(testing::errorMessage([&] { canvas.drawMesh(frontCamera(), mesh, kRed, Shading::Phong); }),
              ::testing::HasSubstr("face 3 refers to vertex 2562 but there are 2562 vertices"));
  mesh = sphere(0.1, Eigen::Vector3d::Zero());
  mesh.colors = Colors::Zero(3, 3);
  EXPECT_THAT(testing::errorMessage([&] { canvas.drawMesh(frontCamera(), mesh, kRed, Shading::Phong); }),
              ::testing::HasSubstr("3 colours for 2562 vertices"));
  EXPECT_THAT(testing::errorMessage([&] { canvas.drawPoints(frontCamera(), TriangleMesh(), kRed, -1.0); }),
              ::testing::HasSubstr("radius of -1"));
}

}  // namespace
}  // namespace humanfit
