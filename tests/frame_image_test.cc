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
  QImage img = ui::FrameToImage(f);
  ASSERT_EQ(img.width(), 5);
  ASSERT_EQ(img.height(), 3);
  EXPECT_EQ(img.pixel(0, 0), qRgb(10, 20, 30));
  EXPECT_EQ(img.pixel(4, 2), qRgb(200, 100, 50));
  EXPECT_EQ(img.pixel(1, 0), qRgb(0, 0, 0));
}

}  // namespace
