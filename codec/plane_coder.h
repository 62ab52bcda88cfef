// Lossless coders of the I-frame planes: colour (RGB) and depth. The I-frame that predicts is
// the one a decoder can rebuild (ibr::NormalizeIFrame: alpha from depth, depth in quanta), so
// "lossless" is exact for it.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "codec/entropy.h"
#include "codec/jpeg_xl.h"
#include "ibr/frame.h"

namespace codec {

// An I-frame plane's coder, as IFRM names it (docs/format.md): the MED coders through zlib or
// zstd, or lossless JPEG XL (libjxl).
enum class PlaneCoding : uint8_t { kZlib = 1, kZstd = 2, kJpegXl = 3 };
inline bool IsPlaneCoding(uint8_t id) { return id >= 1 && id <= 3; }
// What new paper-coding I-frames use (docs/format.md, "Measured": the MED coder with zstd, the
// seed's bytes, stays selectable: `--plane-coder med`).
inline constexpr PlaneCoding kDefaultPlaneCoding = PlaneCoding::kJpegXl;

// Colour: reversible colour transform (G, R-G, B-G), MED (LOCO-I) prediction per channel,
// channel-planar residual bytes, entropy coded. `step` > 1 makes it lossy: the values coded are
// round(c / step) and decode to min(255, v * step) (error at most step / 2). The encoder then
// predicts from QuantizeColor(step) of its I-frame, which codes and decodes to itself exactly.
std::vector<uint8_t> EncodeColorPlane(const ibr::Frame& frame, Entropy method, int step = 1);
ibr::Status DecodeColorPlane(std::span<const uint8_t> data, Entropy method, ibr::Frame* frame,
                             int step = 1);
inline constexpr int kMaxColorStep = 32;
// What a lossy colour plane decodes to, in place (step 1: unchanged).
void QuantizeColor(ibr::Frame* frame, int step);
// The same rounding for colour bytes (each moves by at most step / 2).
void QuantizeBytes(std::span<uint8_t> bytes, int step);

// Depth: background flag plane plus integer depth in quanta, MED prediction on the integers,
// zigzag, four byte planes, entropy coded. The frame must be normalized.
// Depth in multiples of `quantum` (the frame must be normalized with it).
std::vector<uint8_t> EncodeDepthPlane(const ibr::Frame& frame, double quantum, Entropy method);
ibr::Status DecodeDepthPlane(std::span<const uint8_t> data, double quantum, Entropy method,
                             ibr::Frame* frame);

// Object ids (ibr::Frame::objectId, only in a scene with surfaces): piecewise constant, so each
// id is coded as "equal to the left neighbour (the upper one in the first column)" or not: a
// flag plane and the ids that differ, as two byte planes of u16, entropy coded.
std::vector<uint8_t> EncodeObjectIdPlane(const ibr::Frame& frame, Entropy method);
ibr::Status DecodeObjectIdPlane(std::span<const uint8_t> data, Entropy method, ibr::Frame* frame);

}  // namespace codec

namespace codec {

// The same planes in lossless JPEG XL (coder 3): colour as interleaved 8-bit RGB (its levels
// when `step` > 1); depth as a zstd-packed background mask (one bit a pixel) and the quanta as
// 16-bit grey, background filled from the left. Depth fits only when every quantum count is in
// 0..65535 (DepthFitsJxl); otherwise the caller codes that plane with zstd.
// `effort`: libjxl's (codec/jpeg_xl.h); the decoder does not need it.
std::vector<uint8_t> EncodeColorPlaneJxl(const ibr::Frame& frame, int step = 1,
                                         int effort = kJxlEffort);
ibr::Status DecodeColorPlaneJxl(std::span<const uint8_t> data, ibr::Frame* frame, int step = 1);
bool DepthFitsJxl(const ibr::Frame& frame, double quantum);
std::vector<uint8_t> EncodeDepthPlaneJxl(const ibr::Frame& frame, double quantum,
                                         int effort = kJxlEffort);
ibr::Status DecodeDepthPlaneJxl(std::span<const uint8_t> data, double quantum, ibr::Frame* frame);

}  // namespace codec
