// Checksums of frames and byte blocks (CRC-32 via zlib), so a diverging client says so.
#pragma once

#include <cstddef>
#include <cstdint>

#include "ibr/frame.h"

namespace ibr {
uint32_t Crc32(const void* data, size_t size, uint32_t seed = 0);
// CRC-32 of the final image a viewer shows: the RGB bytes in scanline order.
uint32_t FrameChecksum(const ibr::Frame& frame);
}  // namespace ibr
