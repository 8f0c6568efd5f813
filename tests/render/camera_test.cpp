// The named views relative to a subject's frame (its left on the picture's right from the
// front, facing the picture's left from the side, its front toward the bottom from the
// top), a rotated frame, the parsing of view lists, and the camera's projection and rays.
#include "humanfit/render/camera.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "test_support/error_message.h"

namespace humanfit {
namespace {

// Where a world direction points on the picture: (right, up, toward the viewer).
Eigen::Vector3d onPicture(ViewDirection view, const ViewFrame& frame, const Eigen::Vector3d& direction) {
  return viewRotation(view, frame) * direction;
}

TEST(ViewDirections, PutTheSubjectsSidesWhereAViewerSeesThem) {
  const ViewFrame frame;  // +Y up, facing +Z, so its left is +X
  const Eigen::Vector3d left = Eigen::Vector3d::UnitX(), up = Eigen::Vector3d::UnitY(),
                        front = Eigen::Vector3d::UnitZ();
  EXPECT_TRUE(onPicture(ViewDirection::Front, frame, left).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(onPicture(ViewDirection::Front, frame, front).isApprox(Eigen::Vector3d(0, 0, 1)));
  EXPECT_TRUE(onPicture(ViewDirection::Front, frame, up).isApprox(Eigen::Vector3d(0, 1, 0)));
  EXPECT_TRUE(onPicture(ViewDirection::Side, frame, front).isApprox(Eigen::Vector3d(-1, 0, 0)));
  EXPECT_TRUE(onPicture(ViewDirection::Side, frame, left).isApprox(Eigen::Vector3d(0, 0, 1)));
  EXPECT_TRUE(onPicture(ViewDirection::Back, frame, left).isApprox(Eigen::Vector3d(-1, 0, 0)));
  EXPECT_TRUE(onPicture(ViewDirection::Back, frame, front).isApprox(Eigen::Vector3d(0, 0, -1)));
  EXPECT_TRUE(onPicture(ViewDirection::Top, frame, up).isApprox(Eigen::Vector3d(0, 0, 1)));
  EXPECT_TRUE(onPicture(ViewDirection::Top, frame, front).isApprox(Eigen::Vector3d(0, -1, 0)));
  EXPECT_TRUE(onPicture(ViewDirection::Top, frame, left).isApprox(Eigen::Vector3d(1, 0, 0)));
}

TEST(ViewDirections, FollowARotatedFrame) {
  // A body lying face down (its head toward world +Z, facing world -Y), as a registration's root
  // rotation gives it: the front view still shows it upright.
  const Eigen::Matrix3d lying = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const ViewFrame frame = ViewFrame::ofRotation(lying);
  EXPECT_TRUE(frame.up.isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE(frame.forward.isApprox(-Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(onPicture(ViewDirection::Front, frame, frame.up).isApprox(Eigen::Vector3d(0, 1, 0)));
  // A forward direction that leans on the up one is levelled first.
  ViewFrame leaning;
  leaning.forward = Eigen::Vector3d(0, 0.5, 1);
  EXPECT_TRUE(viewRotation(ViewDirection::Front, leaning).isApprox(Eigen::Matrix3d::Identity()));
  EXPECT_TRUE((viewRotation(ViewDirection::Side, leaning) * viewRotation(ViewDirection::Side, leaning).transpose())
                  .isApprox(Eigen::Matrix3d::Identity()));
}

TEST(ViewDirections, ParseListsAndRefuseUnknownNamesAndDegenerateFrames) {
  const std::vector<ViewDirection> all = {ViewDirection::Front, ViewDirection::Side, ViewDirection::Back,
                                          ViewDirection::Top};
  EXPECT_EQ(parseViewDirections("front, side,back ,top"), all);
  EXPECT_EQ(viewDirectionName(parseViewDirection("side")), "side");
  EXPECT_THAT(testing::errorMessage([] { parseViewDirections("front,left"); }),
              ::testing::HasSubstr("unknown view 'left': use front, side, back or top"));
  EXPECT_THAT(testing::errorMessage([] { parseViewDirections(""); }), ::testing::HasSubstr("no views given"));
  ViewFrame parallel;
  parallel.forward = Eigen::Vector3d(0, 2, 0);
  EXPECT_THAT(testing::errorMessage([&] { viewRotation(ViewDirection::Front, parallel); }),
              ::testing::HasSubstr("parallel to the up direction"));
}

TEST(OrthographicCamera, ProjectsToPixelsAndCastsTheRayBack) {
  OrthographicCamera camera;
  camera.rotation = viewRotation(ViewDirection::Side, ViewFrame());
  camera.centre = Eigen::Vector3d(1, 2, 3);
  camera.pixel_x = 50;
  camera.pixel_y = 40;
  camera.pixels_per_unit = 100;
  // From the side, +Z (forward) is to the picture's left and +Y up (smaller pixel y).
  const Eigen::Vector3d p = camera.project(Eigen::Vector3d(1.5, 2.1, 3.2));
  EXPECT_NEAR(p.x(), 50 - 20, 1e-9);
  EXPECT_NEAR(p.y(), 40 - 10, 1e-9);
  EXPECT_NEAR(p.z(), 0.5, 1e-9);  // +X is toward the viewer from the left side
  Eigen::Vector3d origin, direction;
  camera.pixelRay(p.x(), p.y(), origin, direction);
  EXPECT_TRUE(direction.isApprox(Eigen::Vector3d(-1, 0, 0)));
  EXPECT_TRUE(camera.project(origin).isApprox(Eigen::Vector3d(p.x(), p.y(), 0.0)));
  EXPECT_NEAR((origin - Eigen::Vector3d(1.5, 2.1, 3.2)).cross(direction).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace humanfit
