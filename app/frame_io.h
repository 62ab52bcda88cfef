// Writing frames as image files: PNG colour and EXR float depth (OpenImageIO).
#pragma once

#include <string>

#include "ibr/frame.h"
#include "ibr/status.h"

namespace app {
ibr::Status WriteColorPng(const ibr::Frame& frame, const std::string& path);
// Depth as a one-channel float EXR, +inf for background, bit-exact.
ibr::Status WriteDepthExr(const ibr::Frame& frame, const std::string& path);
}  // namespace app
