// Fuzz target: the payload decoders behind the archive's and the network's CRCs, fed directly
// (issue 14: mutations of whole archives almost never get past a chunk's CRC). Input: a
// selector byte, width and height (u16 each, little endian, at most 256), then the payload:
//   0  an IFRM payload, parsed, then its colour and depth planes decoded (zlib, zstd or JPEG XL)
//   1  a PFRM payload, parsed
//   2  a VFRM payload, parsed (without and with a previous camera), then its AV1 unit decoded
//      in every layout and an anchor's depth by the 10-bit plane decoder
//   3  a colour plane, decoded by each entropy coder and JPEG XL, step 1 and 4
//   4  a depth plane, decoded by each entropy coder and JPEG XL
//   5  a residual, decoded by each coder for every third pixel of a textured frame
//   6  a CORR payload (the error-bounded layer), parsed, then applied to a textured frame
// Never a crash, a hang or a huge allocation; the seeds are tests/fuzz/make_payload_seeds.py's.
#include <cstdint>
#include <span>
#include <vector>

#include "codec/av1_coder.h"
#include "codec/depth_coder.h"
#include "codec/frame_payload.h"
#include "codec/plane_coder.h"
#include "codec/residual_coder.h"
#include "codec/warp_video.h"
#include "ibr/camera.h"

namespace {

ibr::Camera CameraOf(int w, int h, double x = 0) {
  ibr::CameraPose p;
  p.eye = {x, -200, 0}, p.target = {0, 0, 0}, p.up = {0, 0, 1};
  p.fovYDegrees = 30, p.width = w, p.height = h;
  return *ibr::Camera::FromPose(p);
}

void VideoFrame(std::span<const uint8_t> payload, int w, int h) {
  const ibr::Camera previous = CameraOf(w, h), before = CameraOf(w, h, 10);
  // Every layout and context a reader meets: the first frame, a later one, the lean layouts'.
  ibr::StatusOr<codec::VideoFrame> f = codec::ParseVideoPayload(payload, w, h);
  for (const codec::VideoPayloadContext& c :
       {codec::VideoPayloadContext{false, &previous, 0},
        codec::VideoPayloadContext{true, nullptr, 0},
        codec::VideoPayloadContext{true, &previous, 7},
        codec::VideoPayloadContext{true, nullptr, 0, true},
        codec::VideoPayloadContext{true, &previous, 7, true},
        codec::VideoPayloadContext{true, &previous, 7, true, {&before, &previous}}})
    if (!f.ok()) f = codec::ParseVideoPayload(payload, w, h, c);
  if (!f.ok()) return;
  for (auto layout : {codec::Av1Layout::kYcocg444, codec::Av1Layout::kYcocgR444x10,
                      codec::Av1Layout::kYcocg420, codec::Av1Layout::kGbr444})
    if (auto d = codec::Av1Decoder::Create(w, h, layout); d.ok()) (void)(*d)->Decode(f->unit, {});
  if (f->depth.empty()) return;
  if (auto d = codec::Av1PlaneDecoder::Create(w, h); d.ok()) {
    ibr::Frame frame(f->camera);
    (void)codec::DecodeLossyDepth(f->depth, 0.125, d->get(), &frame);
  }
}

ibr::Frame Textured(int w, int h) {
  ibr::Frame frame(CameraOf(w, h));
  for (size_t i = 0; i < frame.PixelCount(); ++i)
    frame.color[i] = {static_cast<uint8_t>(i * 7), static_cast<uint8_t>(i * 13),
                      static_cast<uint8_t>(i), 255};
  return frame;
}

void Correction(std::span<const uint8_t> payload, int w, int h) {
  auto parsed = codec::ParseCorrectionPayload(payload, static_cast<uint64_t>(w) * h);
  if (!parsed.ok()) return;
  ibr::Frame frame = Textured(w, h);
  (void)codec::ApplyCorrection(parsed->correction, &frame);
}

void Residual(std::span<const uint8_t> data, int w, int h) {
  ibr::Frame extracted = Textured(w, h);
  std::vector<uint32_t> order;
  for (size_t i = 0; i < extracted.PixelCount(); i += 3) order.push_back(static_cast<uint32_t>(i));
  std::vector<uint8_t> samples;
  for (auto coder : {codec::ResidualCoder::kRawZlib, codec::ResidualCoder::kPredictedZstd})
    (void)codec::DecodeResidual(data, coder, extracted, order, &samples);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 5) return 0;
  const int w = data[1] | (data[2] << 8), h = data[3] | (data[4] << 8);
  if (w < 1 || h < 1 || w > 256 || h > 256) return 0;
  const std::span<const uint8_t> payload(data + 5, size - 5);
  switch (data[0] % 7) {
    case 0:  // an I-frame, with and without the object id plane (a scene with surfaces)
      for (bool ids : {false, true})
        if (auto f = codec::ParseFramePayload(true, payload, w, h, ids); f.ok())
          (void)codec::DecodeIFramePlanes(*f, 0.125);
      break;
    case 1:
      (void)codec::ParseFramePayload(false, payload, w, h);
      break;
    case 2:
      VideoFrame(payload, w, h);
      break;
    case 3:
      for (auto e : {codec::Entropy::kZlib, codec::Entropy::kZstd})
        for (int step : {1, 4}) {
          ibr::Frame frame(CameraOf(w, h));
          (void)codec::DecodeColorPlane(payload, e, &frame, step);
          (void)codec::DecodeColorPlaneJxl(payload, &frame, step);
        }
      break;
    case 4:
      for (auto e : {codec::Entropy::kZlib, codec::Entropy::kZstd}) {
        ibr::Frame frame(CameraOf(w, h));
        (void)codec::DecodeDepthPlane(payload, 0.125, e, &frame);
        (void)codec::DecodeDepthPlaneJxl(payload, 0.125, &frame);
      }
      break;
    case 5:
      Residual(payload, w, h);
      break;
    case 6:
      Correction(payload, w, h);
      break;
  }
  return 0;
}
