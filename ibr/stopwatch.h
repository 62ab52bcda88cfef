// Wall-clock milliseconds, the one time helper every stage and command uses for its figures
// (never for a decision the decoder must repeat: DESIGN.md rule 4).
#pragma once

#include <chrono>

namespace ibr {

using Clock = std::chrono::steady_clock;

inline double Ms(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}
inline double MsSince(Clock::time_point from) { return Ms(from, Clock::now()); }

}  // namespace ibr
