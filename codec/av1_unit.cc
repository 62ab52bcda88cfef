#include "codec/av1_unit.h"

#include <algorithm>

namespace codec {

using ibr::Status;
using ibr::StatusCode;

namespace {

// The OBU header (AV1 5.3.1): forbidden bit 7, type bits 6-3, extension flag bit 2, size
// field flag bit 1; the extension adds one byte.
constexpr uint8_t kForbiddenBit = 0x80, kExtensionBit = 0x04, kSizeFieldBit = 0x02;
constexpr uint8_t kTemporalDelimiter[2] = {0x12, 0x00};  // type 2, with a size field: 0

// AV1's leb128() (4.10.5): up to 8 bytes, the value at most 2^32 - 1; false past the end.
bool ReadLeb128(std::span<const uint8_t> b, size_t* pos, uint64_t* value) {
  *value = 0;
  for (int i = 0; i < 8 && *pos < b.size(); ++i) {
    const uint8_t byte = b[(*pos)++];
    *value |= static_cast<uint64_t>(byte & 0x7f) << (7 * i);
    if (!(byte & 0x80)) return *value <= 0xffffffffu;
  }
  return false;
}

void WriteLeb128(uint64_t v, std::vector<uint8_t>* out) {
  for (; v >= 0x80; v >>= 7) out->push_back(static_cast<uint8_t>(v | 0x80));
  out->push_back(static_cast<uint8_t>(v));
}

// One OBU at `pos`: the length of its header, whether it has a size field, and where its
// payload ends (the end of `b` when it has none). False when it is malformed.
struct Obu {
  size_t start = 0, headerBytes = 0, payloadAt = 0, end = 0;
  bool sized = false;
};
bool ReadObu(std::span<const uint8_t> b, size_t pos, Obu* obu) {
  obu->start = pos;
  if (pos >= b.size() || (b[pos] & kForbiddenBit)) return false;
  obu->sized = b[pos] & kSizeFieldBit;
  obu->headerBytes = (b[pos] & kExtensionBit) ? 2 : 1;
  size_t at = pos + obu->headerBytes;
  if (at > b.size()) return false;
  uint64_t size = b.size() - at;
  if (obu->sized && (!ReadLeb128(b, &at, &size) || size > b.size() - at)) return false;
  obu->payloadAt = at;
  obu->end = at + size;
  return true;
}

}  // namespace

std::optional<std::vector<uint8_t>> BareAv1Unit(std::span<const uint8_t> unit) {
  if (unit.size() < 3 || !std::equal(unit.begin(), unit.begin() + 2, kTemporalDelimiter))
    return std::nullopt;
  Obu obu, last;
  for (size_t pos = 2; pos < unit.size(); pos = obu.end) {
    if (!ReadObu(unit, pos, &obu) || !obu.sized) return std::nullopt;
    last = obu;
  }
  std::vector<uint8_t> bare(unit.begin() + 2, unit.begin() + last.start);
  bare.insert(bare.end(), unit.begin() + last.start, unit.begin() + last.start + last.headerBytes);
  bare[last.start - 2] &= static_cast<uint8_t>(~kSizeFieldBit);
  bare.insert(bare.end(), unit.begin() + last.payloadAt, unit.end());
  auto back = FullAv1Unit(bare);
  if (!back.ok() || !std::equal(back->begin(), back->end(), unit.begin(), unit.end()))
    return std::nullopt;
  return bare;
}

ibr::StatusOr<std::vector<uint8_t>> FullAv1Unit(std::span<const uint8_t> bare) {
  std::vector<uint8_t> unit(kTemporalDelimiter, kTemporalDelimiter + 2);
  unit.reserve(bare.size() + 8);
  Obu obu;
  for (size_t pos = 0;; pos = obu.end) {
    if (!ReadObu(bare, pos, &obu))
      return Status(StatusCode::kCorrupt, "VFRM bare AV1 unit malformed");
    if (obu.sized) {
      unit.insert(unit.end(), bare.begin() + pos, bare.begin() + obu.end);
      continue;
    }
    unit.insert(unit.end(), bare.begin() + pos, bare.begin() + pos + obu.headerBytes);
    unit[unit.size() - obu.headerBytes] |= kSizeFieldBit;
    WriteLeb128(obu.end - obu.payloadAt, &unit);
    unit.insert(unit.end(), bare.begin() + obu.payloadAt, bare.end());
    return unit;
  }
}

}  // namespace codec
