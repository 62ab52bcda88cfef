#include "ibr/camera_path.h"

#include <gtest/gtest.h>

namespace ibr {
namespace {

Box3 Bounds() {
  Box3 b;
  b.Extend({-90, -100, -70});
  b.Extend({90, 120, 110});
  return b;
}

TEST(CameraPath, OrbitCirclesTheCentreAtItsDistance) {
  OrbitParams p;
  p.frames = 36;
  p.elevationDegrees = 0;
  p.distance = 2.0;
  CameraPath path = GenerateOrbit(p, Bounds(), 64, 48).value();
  ASSERT_EQ(path.poses.size(), 36u);
  for (const auto& pose : path.poses) {
    EXPECT_NEAR(Length(pose.eye - Bounds().Center()), 2.0 * Bounds().Radius(), 1e-9);
    EXPECT_NEAR(pose.eye.z, Bounds().Center().z, 1e-9);  // elevation 0: in the axial plane
    EXPECT_EQ(pose.width, 64);
    EXPECT_EQ(pose.height, 48);
  }
  // Starts anterior (-y in LPS).
  EXPECT_LT(path.poses[0].eye.y, Bounds().Center().y - Bounds().Radius());
}

TEST(CameraPath, ZoomMovesMonotonically) {
  ZoomParams p;
  p.frames = 10;
  CameraPath path = GenerateZoom(p, Bounds(), 32, 32).value();
  for (size_t i = 1; i < path.poses.size(); ++i)
    EXPECT_LT(Length(path.poses[i].eye - path.poses[i].target),
              Length(path.poses[i - 1].eye - path.poses[i - 1].target));
}

TEST(CameraPath, KeyframesPassThroughKeys) {
  KeyframeParams p;
  p.frames = 5;
  p.keys = {{{0, -3, 0}}, {{3, 0, 0}}, {{0, 3, 1}}};
  CameraPath path = GenerateKeyframes(p, Bounds(), 32, 32).value();
  Vec3 c = Bounds().Center();
  double r = Bounds().Radius();
  EXPECT_NEAR(Length(path.poses[0].eye - (c + r * Vec3(0, -3, 0))), 0, 1e-9);
  EXPECT_NEAR(Length(path.poses[2].eye - (c + r * Vec3(3, 0, 0))), 0, 1e-9);
  EXPECT_NEAR(Length(path.poses[4].eye - (c + r * Vec3(0, 3, 1))), 0, 1e-9);
}

TEST(CameraPath, JsonRoundTripIsExact) {
  OrbitParams p;
  p.frames = 7;
  CameraPath path = GenerateOrbit(p, Bounds(), 100, 80).value();
  CameraPath back = ParseCameraPath(CameraPathToJson(path), Bounds(), 0, 0).value();
  ASSERT_EQ(back.poses.size(), path.poses.size());
  for (size_t i = 0; i < path.poses.size(); ++i) EXPECT_EQ(back.poses[i], path.poses[i]);
}

TEST(CameraPath, GeneratorInFileResolvesAgainstBounds) {
  std::string text = R"({"size": [40, 30], "generator": {"type": "orbit", "frames": 12,
                        "degrees": 90, "distance": 2.5}})";
  CameraPath path = ParseCameraPath(text, Bounds(), 0, 0).value();
  ASSERT_EQ(path.poses.size(), 12u);
  EXPECT_EQ(path.poses[0].width, 40);
  EXPECT_NEAR(Length(path.poses[3].eye - Bounds().Center()), 2.5 * Bounds().Radius(), 1e-9);
  // Size override from the command line.
  EXPECT_EQ(ParseCameraPath(text, Bounds(), 64, 64).value().poses[0].height, 64);
}

TEST(CameraPath, BadFilesGiveClearErrors) {
  const char* bad[] = {
      "",
      "not json",
      "[]",
      "{}",
      R"({"frames": []})",
      R"({"frames": [{"eye": [0, 0, 1]}]})",
      R"({"frames": [{"eye": [0, 0, 1], "target": [0, 0, 1]}]})",
      R"({"frames": [{"eye": [0, 0], "target": [0, 0, 1]}]})",
      R"({"frames": [{"eye": ["a", 0, 0], "target": [0, 0, 1]}]})",
      R"({"frames": [{"eye": [0, -5, 0], "target": [0, 0, 0], "fov": 0}]})",
      R"({"size": [0, 10], "frames": [{"eye": [0, -5, 0], "target": [0, 0, 0]}]})",
      R"({"generator": {"type": "spiral"}})",
      R"({"generator": {"type": "orbit", "frames": 0}})",
      R"({"generator": {"type": "orbit", "frames": 1e12}})",
      R"({"generator": {"type": "orbit", "axis": [0, 0, 0]}})",
      R"({"generator": {"type": "keyframes", "keys": [{"eye": [1, 0, 0]}]}})",
      R"({"generator": {"type": "orbit", "frames": 2.5}})",
  };
  for (const char* text : bad) {
    auto r = ParseCameraPath(text, Bounds(), 0, 0);
    EXPECT_FALSE(r.ok()) << text;
    EXPECT_EQ(r.status().message().find('\n'), std::string::npos);
  }
  EXPECT_EQ(LoadCameraPath("/nonexistent/path.json", Bounds(), 0, 0).status().code(),
            StatusCode::kNotFound);
}

}  // namespace
}  // namespace ibr
