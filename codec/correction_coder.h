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

// How a correction is coded; MakeCorrection keeps whichever is smaller for the frame.
enum class CorrectionCoding : uint8_t {
  kMaskAndValues = 1,    // a bit per pixel, then the corrected pixels' steps
  kDifferenceImage = 2,  // the quantized difference (a step per channel of every pixel)
  kIntraImage = 3,       // the full render's levels (2E+1 wide) as a lossless JPEG XL image
};

struct Correction {
  CorrectionCoding coding = CorrectionCoding::kMaskAndValues;
  uint8_t maxError = 0;
  uint32_t pixels = 0;          // how many were corrected
  std::vector<uint8_t> mask;    // mask and values: zstd of one bit per pixel, scanline order
  std::vector<uint8_t> values;  // zstd of the steps, channel-planar (of the corrected pixels,
                                // or of every pixel for the difference image)
  // What the other coding would have cost (bytes), for the measurement in docs/results.md.
  size_t alternativeBytes = 0;
  uint32_t checksum = 0;  // FrameChecksum of the corrected image
};

// Builds the correction of `final` towards `truth`: afterwards |corrected - truth| <= maxError
// in every channel of every pixel (a step of 2E+1 per unit: values round to within E, and
// clamping to [0, 255] only moves them closer). Applies it to `final` too.
// `force` 1, 2 or 3 keeps that CorrectionCoding instead of the smaller one (for tests).
Correction MakeCorrection(ibr::Frame* final, const ibr::Frame& truth, int maxError, int force = 0);
// Applies a stored correction; fails kCorrupt on a damaged layer or a checksum that differs.
ibr::Status ApplyCorrection(const Correction& c, ibr::Frame* frame);

}  // namespace codec
