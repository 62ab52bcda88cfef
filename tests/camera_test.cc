#include "ibr/camera.h"

#include <gtest/gtest.h>

namespace ibr {
namespace {

CameraPose Pose() {
  CameraPose p;
  p.eye = {10, -200, 30};
  p.target = {0, 0, 0};
  p.up = {0, 0, 1};
  p.fovYDegrees = 40;
  p.width = 320;
  p.height = 200;
  return p;
}

TEST(Camera, BasisIsOrthonormal) {
  Camera c = Camera::FromPose(Pose()).value();
  EXPECT_NEAR(Length(c.forward()), 1, 1e-15);
  EXPECT_NEAR(Length(c.right()), 1, 1e-15);
  EXPECT_NEAR(Length(c.up()), 1, 1e-15);
  EXPECT_NEAR(Dot(c.forward(), c.right()), 0, 1e-15);
  EXPECT_NEAR(Dot(c.forward(), c.up()), 0, 1e-15);
  EXPECT_GT(c.up().z, 0.9);  // up stays up
}

TEST(Camera, RayThroughPixelProjectsBackToIt) {
  Camera c = Camera::FromPose(Pose()).value();
  for (double px : {0.5, 17.25, 160.0, 319.5})
    for (double py : {0.5, 99.0, 199.5}) {
      Vec3 dir = c.RayDirection(px, py);
      EXPECT_NEAR(Dot(dir, c.forward()), 1.0, 1e-14);  // t is camera depth
      Vec3 p = c.eye() + 123.0 * dir;
      EXPECT_NEAR(c.DepthOf(p), 123.0, 1e-9);
      double qx, qy;
      ASSERT_TRUE(c.Project(p, &qx, &qy));
      EXPECT_NEAR(qx, px, 1e-9);
      EXPECT_NEAR(qy, py, 1e-9);
    }
}

TEST(Camera, TopRowLooksUp) {
  Camera c = Camera::FromPose(Pose()).value();
  EXPECT_GT(Dot(c.RayDirection(160, 0.5), c.up()), 0);
  EXPECT_LT(Dot(c.RayDirection(160, 199.5), c.up()), 0);
  EXPECT_GT(Dot(c.RayDirection(319.5, 100), c.right()), 0);
}

TEST(Camera, BehindCameraDoesNotProject) {
  Camera c = Camera::FromPose(Pose()).value();
  double x = -1, y = -1;
  EXPECT_FALSE(c.Project(c.eye() - 5.0 * c.forward(), &x, &y));
  EXPECT_FALSE(c.Project(c.eye(), &x, &y));
  EXPECT_EQ(x, -1);
}

TEST(Camera, RejectsBadPoses) {
  CameraPose p = Pose();
  p.target = p.eye;
  EXPECT_EQ(Camera::FromPose(p).status().code(), StatusCode::kInvalidArgument);
  p = Pose();
  p.up = p.target - p.eye;
  EXPECT_FALSE(Camera::FromPose(p).ok());
  for (double fov : {0.0, 180.0, -5.0, std::nan(""), 1e-300}) {
    p = Pose();
    p.fovYDegrees = fov;
    EXPECT_FALSE(Camera::FromPose(p).ok()) << fov;
  }
  p = Pose();
  p.width = 0;
  EXPECT_FALSE(Camera::FromPose(p).ok());
  p.width = kMaxImageSide + 1;
  EXPECT_FALSE(Camera::FromPose(p).ok());
  p = Pose();
  p.eye.x = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(Camera::FromPose(p).ok());
}

TEST(Camera, TinyAndHugeFieldsOfViewStayFinite) {
  for (double fov : {1e-6, 0.01, 179.9}) {
    CameraPose p = Pose();
    p.fovYDegrees = fov;
    Camera c = Camera::FromPose(p).value();
    Vec3 d = c.RayDirection(0.5, 0.5);
    EXPECT_TRUE(std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z));
    double x = 0, y = 0;  // a point off the axis projects to a finite pixel
    ASSERT_TRUE(c.Project(p.target + 1e3 * c.right(), &x, &y));
    EXPECT_TRUE(std::isfinite(x) && std::isfinite(y)) << fov;
  }
  // A field of view whose tangent is denormal (archive_fuzz: its projections were infinite) is
  // refused, from a pose and as an exact camera from a stream.
  CameraPose p = Pose();
  p.fovYDegrees = 1e-300;
  EXPECT_FALSE(Camera::FromPose(p).ok());
  const Camera c = Camera::FromPose(Pose()).value();
  EXPECT_FALSE(Camera::FromExact(c.pose(), c.forward(), c.right(), c.up(), 1e-300, 1e-300).ok());
  EXPECT_TRUE(Camera::FromExact(c.pose(), c.forward(), c.right(), c.up(), 0.1, 0.1).ok());
}

}  // namespace
}  // namespace ibr
