// The paper's Plate 1 images of a predicted frame: the extracted image and the residual image.
#pragma once

#include "ibr/encoder.h"

namespace app {
// The paper's Plate 1 residual image: black where R_I decided, blue where a possible hit turned
// out to show nothing, the rendered colour where it showed something.
ibr::Frame ResidualImage(const ibr::EncodedFrame& f, const ibr::Frame& truth);
// The extracted image I_E: R_I's hits and misses, possible hits marked magenta.
ibr::Frame ExtractedImage(const ibr::EncodedFrame& f);
// The same from R_I's classes and the final image alone (what a decoder has): a possible hit
// that shows nothing is one whose final colour is the background's. Empty classes: an I-frame.
ibr::Frame ResidualImage(const std::vector<ibr::PixelClass>& classes, const ibr::Frame& final,
                         ibr::Rgba8 background);
ibr::Frame ExtractedImage(const std::vector<ibr::PixelClass>& classes, const ibr::Frame& final);
}  // namespace app
