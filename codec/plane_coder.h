// Lossless coders of the I-frame planes: colour (RGB) and depth. The I-frame that predicts is
// the one a decoder can rebuild (ibr::NormalizeIFrame: alpha from depth, depth in quanta), so
// "lossless" is exact for it.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "codec/entropy.h"
#include "ibr/frame.h"

namespace codec {

using ibr::kDepthQuantum;

// Colour: reversible colour transform (G, R-G, B-G), MED (LOCO-I) prediction per channel,
// channel-planar residual bytes, entropy coded.
std::vector<uint8_t> EncodeColorPlane(const ibr::Frame& frame, Entropy method);
ibr::Status DecodeColorPlane(std::span<const uint8_t> data, Entropy method, ibr::Frame* frame);

// Depth: background flag plane plus integer depth in quanta, MED prediction on the integers,
// zigzag, four byte planes, entropy coded. The frame must be normalized.
std::vector<uint8_t> EncodeDepthPlane(const ibr::Frame& frame, Entropy method);
ibr::Status DecodeDepthPlane(std::span<const uint8_t> data, Entropy method, ibr::Frame* frame);

}  // namespace codec
