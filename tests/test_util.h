// Helpers shared by tests: a scratch folder per test.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

inline std::string TestDir() {
  const char* base = std::getenv("IBRAC_TEST_TMP");
  std::filesystem::path p = base ? base : std::filesystem::temp_directory_path() / "ibrac_test";
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  p /= std::string(info->test_suite_name()) + "." + info->name();
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}
