#include "ibr/checksum.h"

#include <zlib.h>

#include <algorithm>
#include <vector>

namespace ibr {

uint32_t Crc32(const void* data, size_t size, uint32_t seed) {
  uLong crc = seed;
  const Bytef* p = static_cast<const Bytef*>(data);
  while (size > 0) {
    uInt chunk = static_cast<uInt>(std::min<size_t>(size, 1u << 30));
    crc = crc32(crc, p, chunk);
    p += chunk;
    size -= chunk;
  }
  return static_cast<uint32_t>(crc);
}

uint32_t FrameChecksum(const ibr::Frame& frame) {
  std::vector<uint8_t> rgb = ibr::RgbBytes(frame);
  return Crc32(rgb.data(), rgb.size());
}

}  // namespace ibr
