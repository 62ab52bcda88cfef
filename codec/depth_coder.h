// An anchor's depth coded lossily by AV1 (a 10-bit monochrome plane), the background mask
// inside the plane: the warp only predicts, so a depth or mask error costs prediction quality,
// never exactness (both sides warp from the decoded depth). Depth becomes integer steps of a
// power of two no finer than the stream's quantum, offset by the frame's nearest depth, so the
// 896 foreground levels span its depth range; background is level 0 (below 64 decodes as it).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "codec/av1_coder.h"
#include "ibr/frame.h"

namespace codec {

// `frame` must be normalized with `quantum` (ibr::NormalizeIFrame).
ibr::StatusOr<std::vector<uint8_t>> EncodeLossyDepth(const ibr::Frame& frame, double quantum,
                                                     Av1PlaneEncoder* encoder);
// Fills frame->depth (the camera and size must be the frame's); kCorrupt on bad bytes.
ibr::Status DecodeLossyDepth(std::span<const uint8_t> bytes, double quantum,
                             Av1PlaneDecoder* decoder, ibr::Frame* frame);

}  // namespace codec
