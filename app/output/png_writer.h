// PNG output for the decoder side, through libpng (light enough for a client).
#pragma once

#include <string>

#include "ibr/frame.h"
#include "ibr/status.h"

namespace app {
ibr::Status WritePng(const ibr::Frame& frame, const std::string& path);
}  // namespace app
