#include "ui/frame_image.h"

#include <gtest/gtest.h>

namespace {

TEST(FrameImage, PixelsAndRowOrderSurvive) {
  ibr::CameraPose pose;
  pose.eye = {0, -10, 0};
  pose.width = 5;
  pose.height = 3;
  ibr::Frame f(ibr::Camera::FromPose(pose).value());
  f.color[0] = {10, 20, 30, 255};
  f.color[2 * 5 + 4] = {200, 100, 50, 255};
  f.depth[0] = 5.0f;
  f.depth[2 * 5 + 4] = 9.0f;
  QImage img = ui::FrameToImage(f);
  ASSERT_EQ(img.width(), 5);
  ASSERT_EQ(img.height(), 3);
  EXPECT_EQ(img.pixel(0, 0), qRgb(10, 20, 30));
  EXPECT_EQ(img.pixel(4, 2), qRgb(200, 100, 50));
  EXPECT_EQ(img.pixel(1, 0), qRgb(0, 0, 0));
  QImage depth = ui::DepthToImage(f);
  EXPECT_EQ(qGray(depth.pixel(0, 0)), 255);  // nearest
  EXPECT_EQ(qGray(depth.pixel(4, 2)), 55);   // farthest
  EXPECT_EQ(qGray(depth.pixel(2, 1)), 0);    // background
}

}  // namespace
