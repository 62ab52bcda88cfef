// The lossless colour transform of the 10-bit AV1 layout (YCoCg-R, docs/format.md) back to RGB,
// one row at a time: integer arithmetic only, so every SIMD width gives the same bytes.
#pragma once

#include <cstdint>

namespace codec {

// A row of the 10-bit planes (Y scaled by 4; Co and Cg offset by 512 and scaled by 2, each
// rounded half away from zero) to `width` RGB pixels, clamped to 0..255.
void YcocgRRowToRgb(const uint16_t* y, const uint16_t* co, const uint16_t* cg, int width,
                    uint8_t* rgb);

// The same pixel one at a time: the reference the SIMD row is tested against.
void YcocgRPixelToRgb(int y, int co, int cg, uint8_t* rgb);

}  // namespace codec
