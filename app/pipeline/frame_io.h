// Writing depth as an image file: EXR float depth, one channel Z (OpenEXR). Colour:
// app/output/png_writer.h.
#pragma once

#include <string>

#include "ibr/frame.h"
#include "ibr/status.h"

namespace app {
// Depth as a one-channel float EXR, +inf for background, bit-exact.
ibr::Status WriteDepthExr(const ibr::Frame& frame, const std::string& path);
}  // namespace app
