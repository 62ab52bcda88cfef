#include "codec/depth_coder.h"

#include <algorithm>
#include <cmath>

#include "codec/byte_io.h"

namespace codec {

using ibr::Status;
using ibr::StatusCode;

namespace {

// Plane values: background 0; foreground kFirst + depth steps. A decoded value below kCut is
// background, so the mask travels inside the plane (lossily: only the prediction depends on it).
constexpr int kFirst = 128, kCut = 64, kLevels = 1024 - kFirst;
constexpr int kMinLog2Step = -6, kMaxLog2Step = 16;

}  // namespace

ibr::StatusOr<std::vector<uint8_t>> EncodeLossyDepth(const ibr::Frame& f, double quantum,
                                                     Av1PlaneEncoder* encoder) {
  double lo = INFINITY, hi = -INFINITY;
  for (float d : f.depth)
    if (d != ibr::kBackgroundDepth) lo = std::min(lo, double(d)), hi = std::max(hi, double(d));
  int log2Step = static_cast<int>(std::lround(std::log2(quantum)));
  if (!(lo <= hi)) lo = hi = 0;
  while (log2Step < kMaxLog2Step && (hi - lo) / std::ldexp(1.0, log2Step) > kLevels - 2)
    ++log2Step;
  const double step = std::ldexp(1.0, log2Step);
  const int32_t offset = static_cast<int32_t>(std::floor(lo / step));
  std::vector<uint16_t> plane(f.PixelCount(), 0);
  for (size_t i = 0; i < f.PixelCount(); ++i) {
    if (f.depth[i] == ibr::kBackgroundDepth) continue;
    const double v = std::round(f.depth[i] / step) - offset;
    plane[i] = static_cast<uint16_t>(kFirst + std::clamp(v, 0.0, double(kLevels - 1)));
  }
  auto unit = encoder->Encode(plane, nullptr);
  if (!unit.ok()) return unit.status();
  ByteWriter out;
  out.U32(static_cast<uint32_t>(offset));
  out.U8(static_cast<uint8_t>(log2Step - kMinLog2Step));
  out.U32(static_cast<uint32_t>(unit->size()));
  out.Bytes(*unit);
  return std::move(out.bytes());
}

Status DecodeLossyDepth(std::span<const uint8_t> bytes, double quantum, Av1PlaneDecoder* decoder,
                        ibr::Frame* f) {
  ByteReader in(bytes);
  const int32_t offset = static_cast<int32_t>(in.U32());
  const int log2Step = int(in.U8()) + kMinLog2Step;
  const uint8_t* unitData = nullptr;
  const uint32_t unitBytes = in.U32();
  in.Take(unitBytes, &unitData);
  if (!in.ok() || in.remaining() != 0 || log2Step > kMaxLog2Step ||
      std::ldexp(1.0, log2Step) < quantum || std::abs(offset) > (1 << 23))
    return Status(StatusCode::kCorrupt, "lossy depth: fields out of range");
  auto plane = decoder->Decode(std::span(unitData, unitBytes));
  if (!plane.ok()) return plane.status();
  if (plane->size() != f->PixelCount())
    return Status(StatusCode::kCorrupt, "lossy depth: plane of the wrong size");
  const double step = std::ldexp(1.0, log2Step);
  for (size_t i = 0; i < f->PixelCount(); ++i) {
    const int v = (*plane)[i];
    f->depth[i] = v < kCut ? ibr::kBackgroundDepth
                           : static_cast<float>((double(offset) + std::max(0, v - kFirst)) * step);
  }
  return Status::Ok();
}

}  // namespace codec
