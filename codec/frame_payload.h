// The payload of an I-frame or a predicted frame, as both the archive (IFRM, PFRM chunks) and
// the network stream carry it (docs/format.md, docs/protocol.md).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "codec/correction_coder.h"
#include "codec/entropy.h"
#include "codec/plane_coder.h"
#include "codec/residual_coder.h"
#include "codec/warp_video.h"
#include "ibr/camera.h"
#include "ibr/frame.h"
#include "ibr/references.h"
#include "ibr/status.h"

namespace codec {

// kVideo: a frame of the video coding (archive v2, VFRM).
enum class ChunkFrameType : uint8_t { kIFrame = 0, kPredicted = 1, kVideo = 2 };

// One frame as stored, not yet decoded.
struct StoredFrame {
  ChunkFrameType type = ChunkFrameType::kIFrame;
  uint32_t frameIndex = 0;
  uint32_t id = 0;  // an I-frame's own id, or a predicted frame's (primary) reference I-frame id
  std::optional<uint32_t> secondId;  // a predicted frame's second reference, if any
  ibr::References references() const { return {id, secondId}; }
  ibr::Camera camera;
  uint32_t checksum = 0;  // FrameChecksum of the final image
  // I-frame planes
  PlaneCoding colorCoding = PlaneCoding::kZstd, depthCoding = PlaneCoding::kZstd,
              frontCoding = PlaneCoding::kZstd;
  uint8_t colorStep = 1;  // 1 lossless; > 1 lossy (codec/plane_coder.h)
  std::vector<uint8_t> color, depth;
  std::vector<uint8_t> front;  // optional: the front plane (ibr::Frame::front), coded as a gap
  PlaneCoding idCoding = PlaneCoding::kZstd;  // zlib or zstd
  std::vector<uint8_t> ids;  // with object ids (HEAD rules bit 2): EncodeObjectIdPlane
  // residual
  ResidualCoder residualCoder = ResidualCoder::kPredictedZstd;
  uint32_t residualPixels = 0;
  std::vector<uint8_t> residual;
  uint64_t chunkOffset = 0, chunkBytes = 0;
  // The error-bounded layer (a CORR chunk right after the frame's), when the encoder wrote one.
  bool corrected = false;
  Correction correction;
  uint64_t correctionBytes = 0;
  // kVideo: the frame as the video decoder takes it.
  VideoFrame video;
};

// `iframe` must be normalized (ibr::NormalizeIFrame) and, for colorStep > 1, QuantizeColor'ed.
// `depthQuantum`: the stream header's (ibr::NormalizeIFrame with it). An I-frame with object ids
// (Frame::objectId) carries them after its depth plane; the stream's header must say so.
// `coding` kJpegXl: colour, depth and front in JPEG XL (a depth or front plane whose quanta do
// not fit 16 bits, and the ids, in zstd); kZlib or kZstd: every plane with the MED coders.
std::vector<uint8_t> EncodeIFramePayload(uint32_t frameIndex, uint32_t id, const ibr::Frame& iframe,
                                         uint32_t checksum, int colorStep, PlaneCoding coding,
                                         double depthQuantum);
// `final` is the final image, `order` the possible hits in scanline order, `samples` their RGB;
// a second reference is written after the residual (docs/format.md, PFRM).
std::vector<uint8_t> EncodePredictedPayload(uint32_t frameIndex, const ibr::References& references,
                                            const ibr::Frame& final,
                                            std::span<const uint32_t> order,
                                            std::span<const uint8_t> samples, uint32_t checksum,
                                            ResidualCoder coder);
// Parses a payload for frames of width x height; every length is checked against what is left
// and every count against its limit. Fails kCorrupt with a one-line reason. `objectIds`: the
// header's rules bit 2 (every I-frame carries an id plane).
ibr::StatusOr<StoredFrame> ParseFramePayload(bool iframe, std::span<const uint8_t> payload,
                                             int width, int height, bool objectIds = false);

// A VFRM payload (the video coding) as a stored frame of type kVideo (ParseVideoPayload with
// the stream's layout and the frame before it in the stream, if any).
ibr::StatusOr<StoredFrame> ParseVideoFramePayload(std::span<const uint8_t> payload, int width,
                                                  int height, const VideoPayloadContext& context);

// The error-bounded layer of frame `frameIndex` (a CORR chunk, docs/format.md).
std::vector<uint8_t> EncodeCorrectionPayload(uint32_t frameIndex, const Correction& correction);
struct ParsedCorrection {
  uint32_t frameIndex = 0;
  Correction correction;
};
// For frames of `pixels` pixels; fails kCorrupt with a one-line reason.
ibr::StatusOr<ParsedCorrection> ParseCorrectionPayload(std::span<const uint8_t> payload,
                                                       uint64_t pixels);

// A video frame with its error-bounded layer in one message (protocol 4's VCOR): LEB128 length,
// the VFRM payload, the CORR payload. The parsed frame carries the correction (`corrected`).
std::vector<uint8_t> EncodeBoundedVideoPayload(std::span<const uint8_t> vfrm, uint32_t frameIndex,
                                               const Correction& correction);
ibr::StatusOr<StoredFrame> ParseBoundedVideoFramePayload(std::span<const uint8_t> payload,
                                                         int width, int height,
                                                         const VideoPayloadContext& context);

// An I-frame's planes, decoded and checked against its checksum.
ibr::StatusOr<ibr::Frame> DecodeIFramePlanes(const StoredFrame& iframe, double depthQuantum);

}  // namespace codec
