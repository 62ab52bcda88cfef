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
// The colour that marks a possible hit made by `rule` (docs/prediction.md): orange unseen start,
// yellow behind at the first pixel, red unconnected crossing, magenta silhouette guard, cyan
// leaves the image, green the front rule.
ibr::Rgba8 PossibleHitColor(ibr::PossibleHitRule rule);
// The extracted image I_E: R_I's hits and misses, possible hits coloured by their rule.
ibr::Frame ExtractedImage(const std::vector<ibr::PixelClass>& classes,
                          const std::vector<ibr::PossibleHitRule>& rules, const ibr::Frame& final);
ibr::Frame ExtractedImage(const ibr::EncodedFrame& f);
}  // namespace app
