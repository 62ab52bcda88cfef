// The error-bounded layer: after prediction, every pixel that differs from the full render by
// more than E (any channel) is corrected. Corrections are not address-free (a decoder cannot
// rediscover them), so they travel as a coded mask plus values.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "ibr/frame.h"
#include "ibr/status.h"

namespace codec {

inline constexpr int kMaxCorrectionError = 64;

struct Correction {
  uint8_t maxError = 0;
  uint32_t pixels = 0;             // how many were corrected
  std::vector<uint8_t> mask;       // zstd of one bit per pixel, scanline order
  std::vector<uint8_t> values;     // zstd of the per-channel steps, channel-planar
  uint32_t checksum = 0;           // FrameChecksum of the corrected image
};

// Builds the correction of `final` towards `truth`: afterwards |corrected - truth| <= maxError
// in every channel of every pixel (a step of 2E+1 per unit: values round to within E, and
// clamping to [0, 255] only moves them closer). Applies it to `final` too.
Correction MakeCorrection(ibr::Frame* final, const ibr::Frame& truth, int maxError);
// Applies a stored correction; fails kCorrupt on a damaged layer or a checksum that differs.
ibr::Status ApplyCorrection(const Correction& c, ibr::Frame* frame);

}  // namespace codec
