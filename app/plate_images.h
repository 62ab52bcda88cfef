// The paper's Plate 1 images of a predicted frame: the extracted image and the residual image.
#pragma once

#include "ibr/encoder.h"

namespace app {
// The paper's Plate 1 residual image: black where R_I decided, blue where a possible hit turned
// out to show nothing (R_M's colour there is the background's), the rendered colour elsewhere.
// Made from R_I's classes and the final image alone, so a decoder draws the same image as the
// encoder. Empty classes (an I-frame): all black.
ibr::Frame ResidualImage(const std::vector<ibr::PixelClass>& classes, const ibr::Frame& final,
                         ibr::Rgba8 background);
ibr::Frame ResidualImage(const ibr::EncodedFrame& f, ibr::Rgba8 background);
// The extracted image I_E: R_I's hits and misses, possible hits marked magenta.
ibr::Frame ExtractedImage(const std::vector<ibr::PixelClass>& classes, const ibr::Frame& final);
ibr::Frame ExtractedImage(const ibr::EncodedFrame& f);
}  // namespace app
