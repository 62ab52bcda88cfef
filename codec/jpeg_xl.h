// Lossless JPEG XL (libjxl) for the I-frame planes of the paper coding: interleaved 8-bit RGB
// (the colour, or its levels when lossy) and 16-bit grey (depth in quanta). libjxl runs on
// TBB's pool (the caller's arena). A decoder takes only a still image of exactly the size,
// channels and bit depth it expects; anything else, a damaged stream or a truncated one, is
// kCorrupt, never an abort.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "ibr/status.h"

namespace codec {

struct JxlPlaneShape {
  int width = 0, height = 0;
  int channels = 3;       // 1 (grey) or 3 (RGB), interleaved
  int bitsPerSample = 8;  // 8 (bytes) or 16 (native-endian uint16)
  size_t Bytes() const {
    return static_cast<size_t>(width) * height * channels * (bitsPerSample > 8 ? 2 : 1);
  }
};

// libjxl's effort (1..9) for every plane: docs/format.md measures 2, 3 and 5 (bytes against
// encode and decode time on the ch2 orbit); lossless at any effort, the stream's meaning does
// not depend on it.
inline constexpr int kJxlEffort = 3;

std::vector<uint8_t> EncodeJxlLossless(std::span<const uint8_t> pixels, const JxlPlaneShape& shape,
                                       int effort = kJxlEffort);
ibr::Status DecodeJxlLossless(std::span<const uint8_t> data, const JxlPlaneShape& shape,
                              std::vector<uint8_t>* pixels);

}  // namespace codec
