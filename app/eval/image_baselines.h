// The still-image coders the paper's Fig. 6 codes the residual image with: PNG (libpng), JPEG at
// quality 75 (libjpeg-turbo) and GIF with a 256-colour palette (giflib's median-cut quantizer).
#pragma once

#include <cstddef>
#include <string>

#include "ibr/frame.h"

namespace app {

// Writes `frame`'s colour as FILE (the format from `format`: "png", "jpeg75" or "gif") and
// returns the file's size; 0 when it cannot be written.
size_t ImageFileBytes(const ibr::Frame& frame, const std::string& file, const std::string& format);

}  // namespace app
