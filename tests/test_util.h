// Helpers shared by tests: a scratch folder per test.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "ibr/camera.h"

inline std::string TestDir() {
  const char* base = std::getenv("IBRAC_TEST_TMP");
  std::filesystem::path p = base ? base : std::filesystem::temp_directory_path() / "ibrac_test";
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  p /= std::string(info->test_suite_name()) + "." + info->name();
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

// A camera at `eye` looking at `target` (test scenes are valid by construction).
inline ibr::Camera LookAt(ibr::Vec3 eye, ibr::Vec3 target, int w, int h, double fov = 30,
                          ibr::Vec3 up = {0, 0, 1}) {
  ibr::CameraPose p;
  p.eye = eye;
  p.target = target;
  p.up = up;
  p.fovYDegrees = fov;
  p.width = w;
  p.height = h;
  return ibr::Camera::FromPose(p).value();
}
