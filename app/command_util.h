// Small helpers every ibrac command shares: wall-clock milliseconds and the one-line error.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace app {

using Clock = std::chrono::steady_clock;

inline double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// Prints "ibrac: message" on stderr and returns the failing exit code, 1.
inline int Fail(const std::string& message) {
  std::fprintf(stderr, "ibrac: %s\n", message.c_str());
  return 1;
}

}  // namespace app
