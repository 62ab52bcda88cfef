#include "codec/warp_video.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "codec/av1_unit.h"
#include "codec/byte_io.h"
#include "codec/camera_coder.h"
#include "codec/depth_coder.h"
#include "codec/plane_coder.h"
#include "ibr/checksum.h"
#include "ibr/image_metrics.h"
#include "ibr/stopwatch.h"

namespace codec {

using ibr::Status;
using ibr::StatusCode;

namespace {

constexpr uint8_t kKeyFlag = 1, kAnchorFlag = 2, kWarpFlag = 4, kCameraChangeFlag = 8;
// Compact fields (docs/format.md): LEB128 lengths, the depth's only on an anchor.
constexpr uint8_t kCompactFlag = 16;
// The camera as a pose change (codec::WritePoseChange) in place of the 21-double change.
constexpr uint8_t kPoseChangeFlag = 32;
// The unit stored bare (codec/av1_unit.h): VIDC frame layout 2 only.
constexpr uint8_t kBareUnitFlag = 128;
constexpr uint32_t kMaxUnitBytes = 64u << 20;

using ibr::Clock;
using ibr::Ms;

}  // namespace

namespace {
// The lean layout (VIDC frame layout 1): the frame index follows the flags only with this flag
// (a key frame, or an index other than the previous one's + 1).
constexpr uint8_t kIndexFlag = 64;

// What a key frame's pose change starts from in the lean layout (docs/format.md): the eye at
// the origin looking along +z, up +y, tan(fovY / 2) = 1 (90 degrees), the stream's image size;
// built with IEEE operations only, the same on both sides.
ibr::StatusOr<ibr::Camera> KeyOrigin(int width, int height) {
  ibr::CameraPose pose;
  pose.eye = {0, 0, 0}, pose.target = {0, 0, 1}, pose.up = {0, 1, 0};
  pose.fovYDegrees = 90.0, pose.width = width, pose.height = height;
  return ibr::Camera::FromPoseAndTangent(pose, 1.0);
}

// The camera whole (a key frame, or no previous frame), as a pose change, or as a change. In
// the lean layout a key frame's camera is a pose change from KeyOrigin where it can be.
uint8_t WriteFrameCamera(const VideoFrame& f, const VideoPayloadContext& c, ByteWriter* out) {
  const ibr::Camera* previous = c.previous;
  if (!previous || f.key) {
    if (c.lean && f.key) {
      auto origin = KeyOrigin(f.camera.width(), f.camera.height());
      if (origin.ok() && WritePoseChange(f.camera, *origin, out)) return kPoseChangeFlag;
    }
    WriteCamera(f.camera, out);
    return 0;
  }
  if (WritePoseChange(f.camera, *previous, out, c.earlier)) return kPoseChangeFlag;
  WriteCameraDelta(f.camera, *previous, out);
  return kCameraChangeFlag;
}
}  // namespace

std::vector<uint8_t> EncodeVideoPayload(const VideoFrame& f, const VideoPayloadContext& c) {
  ByteWriter p, camera;
  uint8_t flags = static_cast<uint8_t>((f.key ? kKeyFlag : 0) | (f.anchor ? kAnchorFlag : 0) |
                                       (f.warped ? kWarpFlag : 0) | kCompactFlag);
  flags |= WriteFrameCamera(f, c, &camera);
  const auto bare = c.lean && c.bareUnits ? BareAv1Unit(f.unit) : std::nullopt;
  if (bare) flags |= kBareUnitFlag;
  const std::span<const uint8_t> unit = bare ? std::span<const uint8_t>(*bare) : f.unit;
  const bool implied = c.lean && c.previous && !f.key && f.frameIndex == c.previousIndex + 1;
  if (c.lean) {
    p.U8(static_cast<uint8_t>(flags | (implied ? 0 : kIndexFlag)));
    if (!implied) p.U32(f.frameIndex);
  } else {
    p.U32(f.frameIndex);
    p.U8(flags);
  }
  p.Bytes(camera.bytes());
  p.U32(f.checksum);
  // The lean layout leaves out the last length: that field takes the rest of the payload.
  if (!c.lean || f.anchor) p.Varint(static_cast<uint32_t>(unit.size()));
  p.Bytes(unit);
  if (f.anchor) {
    if (!c.lean) p.Varint(static_cast<uint32_t>(f.depth.size()));
    p.Bytes(f.depth);
  }
  return std::move(p.bytes());
}

namespace {

// The camera as the flags say: whole, as a change of the 21 doubles, or as a pose change (a
// lean key frame's from KeyOrigin).
ibr::StatusOr<ibr::Camera> ReadFrameCamera(ByteReader* p, uint8_t flags, bool key,
                                           const VideoPayloadContext& c, int width, int height) {
  const ibr::Camera* previous = c.previous;
  const bool change = flags & kCameraChangeFlag, pose = flags & kPoseChangeFlag;
  if (pose && key && c.lean && !change) {
    auto origin = KeyOrigin(width, height);
    if (!origin.ok()) return Status(StatusCode::kCorrupt, "VFRM image size out of range");
    return ReadPoseChange(p, *origin);
  }
  if ((change || pose) && (key || !previous))
    return Status(StatusCode::kCorrupt, "VFRM camera change without a previous frame");
  if (change && pose) return Status(StatusCode::kCorrupt, "VFRM has two camera changes");
  if (pose) return ReadPoseChange(p, *previous, c.earlier);
  return change ? ReadCameraDelta(p, *previous) : ReadCamera(p);
}

// A length, u32 or (compact) LEB128, followed by that many bytes (at most 64 MiB); with `rest`,
// no length: the rest of the payload.
bool ReadSized(ByteReader* p, bool compact, bool nonEmpty, bool rest, std::vector<uint8_t>* out) {
  const uint8_t* data = nullptr;
  const uint32_t n =
      rest      ? static_cast<uint32_t>(std::min<size_t>(p->remaining(), kMaxUnitBytes + 1))
      : compact ? p->Varint()
                : p->U32();
  if (!p->ok() || (nonEmpty && n == 0) || n > kMaxUnitBytes || !p->Take(n, &data)) return false;
  out->assign(data, data + n);
  return true;
}

// The flags and the frame index, in the order of the stream's layout.
Status ReadFlagsAndIndex(ByteReader* p, const VideoPayloadContext& c, uint8_t* flags,
                         uint32_t* index) {
  constexpr uint8_t kKnown =
      kKeyFlag | kAnchorFlag | kWarpFlag | kCameraChangeFlag | kCompactFlag | kPoseChangeFlag;
  if (!c.lean) {
    *index = p->U32();
    *flags = p->U8();
    if (!p->ok() || (*flags & ~kKnown) != 0)
      return Status(StatusCode::kCorrupt, "VFRM flags out of range");
    return Status::Ok();
  }
  *flags = p->U8();
  const uint8_t bare = c.bareUnits ? kBareUnitFlag : 0;
  if (!p->ok() || (*flags & ~(kKnown | kIndexFlag | bare)) != 0 || !(*flags & kCompactFlag))
    return Status(StatusCode::kCorrupt, "VFRM flags out of range");
  const bool given = *flags & kIndexFlag;
  if (!given && (!c.previous || (*flags & kKeyFlag)))
    return Status(StatusCode::kCorrupt, "VFRM frame index missing");
  if (!given && c.previousIndex == UINT32_MAX)
    return Status(StatusCode::kCorrupt, "VFRM frame index out of range");
  *index = given ? p->U32() : c.previousIndex + 1;
  if (!p->ok()) return Status(StatusCode::kCorrupt, "VFRM frame index missing");
  return Status::Ok();
}

}  // namespace

ibr::StatusOr<VideoFrame> ParseVideoPayload(std::span<const uint8_t> payload, int width, int height,
                                            const VideoPayloadContext& c) {
  ByteReader p(payload);
  VideoFrame f;
  uint8_t flags = 0;
  IBR_RETURN_IF_ERROR(ReadFlagsAndIndex(&p, c, &flags, &f.frameIndex));
  f.key = flags & kKeyFlag, f.anchor = flags & kAnchorFlag, f.warped = flags & kWarpFlag;
  const bool compact = flags & kCompactFlag;
  auto camera = ReadFrameCamera(&p, flags, f.key, c, width, height);
  if (!camera.ok()) return camera.status();
  f.camera = *camera;
  if (f.camera.width() != width || f.camera.height() != height)
    return Status(StatusCode::kCorrupt, "VFRM camera size differs from the header's");
  f.checksum = p.U32();
  if (!ReadSized(&p, compact, true, c.lean && !f.anchor, &f.unit))
    return Status(StatusCode::kCorrupt, "VFRM unit length out of range");
  if (flags & kBareUnitFlag) {
    auto unit = FullAv1Unit(f.unit);
    if (!unit.ok()) return unit.status();
    f.unit = std::move(unit).value();
  }
  if ((!compact || f.anchor) && !ReadSized(&p, compact, compact, c.lean, &f.depth))
    return Status(StatusCode::kCorrupt, "VFRM depth length out of range");
  if (p.remaining() != 0 || f.anchor != !f.depth.empty() || (f.key && f.warped))
    return Status(StatusCode::kCorrupt, "VFRM fields disagree");
  return f;
}

namespace {
void FillColour(std::span<const uint8_t> rgb, ibr::Frame* f) {
  for (size_t i = 0; i < f->PixelCount(); ++i)
    f->color[i] = {rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2], 255};
}
}  // namespace

ibr::Frame FrameFromRgb(const ibr::Camera& camera, std::span<const uint8_t> rgb) {
  ibr::Frame f(camera);
  FillColour(rgb, &f);
  return f;
}

ibr::Frame ColourFrameFromRgb(const ibr::Camera& camera, std::span<const uint8_t> rgb) {
  ibr::Frame f(camera, ibr::Frame::ColourOnly{});
  FillColour(rgb, &f);
  return f;
}

namespace {

// A possible hit's colour: the anchor's pixel where the walk's hint (a target-camera depth)
// projects, when it lands on a stored surface; else the previous frame's pixel.
const uint8_t* FillPossibleHit(const ibr::Frame& anchor, const ibr::Camera& camera, int x, int y,
                               float hint, std::span<const uint8_t> previous, uint8_t* scratch) {
  ibr::Rgba8 c;
  if (!ibr::ColorAtHint(anchor, camera, x, y, hint, &c))
    return &previous[3 * (static_cast<size_t>(y) * camera.width() + x)];
  scratch[0] = c.r, scratch[1] = c.g, scratch[2] = c.b;
  return scratch;
}

}  // namespace

Warp WarpPicture(const ibr::Frame& reference, const ibr::Camera& camera,
                 std::span<const uint8_t> previous, const ibr::Box3& bounds,
                 const ibr::PredictionSettings& prediction) {
  ibr::ImageBasedRenderer ri(reference, bounds, prediction);
  ibr::ExtractedImage extracted(camera);
  ri.Extract(&extracted);
  Warp out;
  out.rgb.resize(extracted.frame.PixelCount() * 3);
  out.depth = std::move(extracted.frame.depth);
  const int w = camera.width();
  for (size_t i = 0; i < extracted.frame.PixelCount(); ++i) {
    if (extracted.classes[i] == ibr::PixelClass::kPossibleHit) {
      out.possibleAt.push_back(static_cast<uint32_t>(i));
      uint8_t scratch[3];
      const float hint = extracted.hints[i];
      const uint8_t* c = FillPossibleHit(reference, camera, static_cast<int>(i % w),
                                         static_cast<int>(i / w), hint, previous, scratch);
      for (int k = 0; k < 3; ++k) out.rgb[3 * i + k] = c[k];
      out.depth[i] = hint > 0 ? hint : ibr::kBackgroundDepth;
      continue;
    }
    const ibr::Rgba8& c = extracted.frame.color[i];
    out.rgb[3 * i] = c.r, out.rgb[3 * i + 1] = c.g, out.rgb[3 * i + 2] = c.b;
  }
  return out;
}

namespace {

// The warp of `reference` into `camera` over `previous` (the last decoded frame); a camera
// smaller than the stream's (a coarse preview) samples `previous` at its pixels.
Warp PredictFrom(const ibr::Frame& reference, std::span<const uint8_t> previous,
                 const VideoStreamInfo& info, const ibr::Camera& camera) {
  const int w = camera.width(), h = camera.height(), W = info.width, H = info.height;
  if ((w == W && h == H) || previous.empty())
    return WarpPicture(reference, camera, previous, info.bounds, info.prediction);
  std::vector<uint8_t> sampled(3 * static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t from =
          static_cast<size_t>(std::min(H - 1, y * H / h)) * W + std::min(W - 1, x * W / w);
      std::copy_n(&previous[3 * from], 3, &sampled[3 * (static_cast<size_t>(y) * w + x)]);
    }
  return WarpPicture(reference, camera, sampled, info.bounds, info.prediction);
}

}  // namespace

Warp VideoState::Predict(const ibr::Camera& camera) const {
  if (!reference_) return {};
  return PredictFrom(*reference_, previous_, info_, camera);
}

namespace {
// The warp of `reference` into `camera` as a picture (a coarse pass with `step` above 1).
ibr::StatusOr<ibr::Frame> PreviewOf(const std::shared_ptr<const ibr::Frame>& reference,
                                    std::span<const uint8_t> previous, const VideoStreamInfo& info,
                                    const ibr::Camera& camera, int step) {
  if (!reference) return Status(StatusCode::kNotFound, "no reference received yet");
  return ibr::CoarsePreview(camera, step, [&](const ibr::Camera& c) -> ibr::StatusOr<ibr::Frame> {
    return FrameFromRgb(c, PredictFrom(*reference, previous, info, c).rgb);
  });
}
}  // namespace

ibr::StatusOr<ibr::Frame> VideoPreviewer::Preview(const ibr::Camera& camera, int step) const {
  return PreviewOf(reference_, previous_, info_, camera, step);
}

namespace {

// The rebuilt depth of a predicted reference: the warp's, with possible hits that decoded to the
// background colour made background (their hint named a surface the frame does not show).
std::vector<float> RebuiltDepth(Warp predicted, std::span<const uint8_t> rgb,
                                const VideoStreamInfo& info) {
  if (!info.backgroundFromColour) return std::move(predicted.depth);
  const ibr::Rgba8 b = info.prediction.background;
  const int bg[3] = {b.r, b.g, b.b};
  for (uint32_t i : predicted.possibleAt) {
    bool background = true;
    for (int k = 0; k < 3; ++k)
      background = background && std::abs(rgb[3 * size_t{i} + k] - bg[k]) <= kBackgroundTolerance;
    if (background) predicted.depth[i] = ibr::kBackgroundDepth;
  }
  return std::move(predicted.depth);
}

}  // namespace

Status VideoState::Advance(const VideoFrame& frame, std::vector<uint8_t> finalRgb, Warp predicted) {
  std::vector<float> rebuiltDepth = RebuiltDepth(std::move(predicted), finalRgb, info_);
  std::shared_ptr<ibr::Frame> next;
  if (frame.anchor) {
    // The anchor predicts as every decoder rebuilds it: decoded colour, decoded depth.
    next = std::make_shared<ibr::Frame>(FrameFromRgb(frame.camera, finalRgb));
    if (info_.lossyDepth) {
      if (!depthDecoder_) {
        auto d = Av1PlaneDecoder::Create(info_.width, info_.height);
        if (!d.ok()) return d.status();
        depthDecoder_ = std::move(d).value();
      }
      IBR_RETURN_IF_ERROR(
          DecodeLossyDepth(frame.depth, info_.depthQuantum, depthDecoder_.get(), next.get()));
    } else {
      IBR_RETURN_IF_ERROR(
          DecodeDepthPlane(frame.depth, info_.depthQuantum, Entropy::kZstd, next.get()));
    }
  } else if (info_.predictedReferences && !rebuiltDepth.empty()) {
    next = std::make_shared<ibr::Frame>(FrameFromRgb(frame.camera, finalRgb));
    next->depth = std::move(rebuiltDepth);
  }
  if (next) {
    ibr::NormalizeIFrame(next.get(), info_.depthQuantum);
    reference_ = std::move(next);
  }
  sinceKey_ = frame.key ? 0 : sinceKey_ + 1;
  previous_ = std::move(finalRgb);
  return Status::Ok();
}

double CameraMotionDegrees(const ibr::Camera& from, const ibr::Camera& to) {
  const double c = std::clamp(ibr::Dot(from.forward(), to.forward()), -1.0, 1.0);
  const double distance = std::max(1e-9, ibr::Length(to.pose().target - to.eye()));
  const double shift = std::min(1.0, ibr::Length(to.eye() - from.eye()) / distance);
  return (std::acos(c) + std::asin(shift)) * 180.0 / M_PI;
}

ibr::StatusOr<std::unique_ptr<VideoEncoder>> VideoEncoder::Create(
    const ibr::ModelRenderer& renderer, const VideoStreamInfo& info, const VideoSettings& s) {
  if (s.anchorEvery < 1) return Status(StatusCode::kInvalidArgument, "anchor spacing below 1");
  if (s.maxError > kMaxCorrectionError || (s.maxError >= 0 && s.finalImageSource))
    return Status(StatusCode::kInvalidArgument,
                  "the error bound is 0..64, against the full render (not a final-image source)");
  if (!ibr::IsValidDepthQuantum(info.depthQuantum))
    return Status(StatusCode::kInvalidArgument, "depth quantum not a power of two in 1/64..1");
  Av1Settings av1 = s.av1;
  av1.layout = info.layout;
  auto coder = Av1Encoder::Create(info.width, info.height, av1);
  if (!coder.ok()) return coder.status();
  auto e = std::unique_ptr<VideoEncoder>(new VideoEncoder(renderer, info, s));
  e->av1_ = std::move(coder).value();
  if (s.targetBytesPerFrame > 0) e->rate_.emplace(s.targetBytesPerFrame, s.av1.quantizer);
  if (s.finalImageSource)
    e->source_ = std::make_unique<ibr::Encoder>(renderer, info.bounds, *s.finalImageSource);
  if (info.lossyDepth) {
    auto depth = Av1PlaneEncoder::Create(info.width, info.height, s.depthQuality, s.av1.cpuUsed);
    if (!depth.ok()) return depth.status();
    e->depth_ = std::move(depth).value();
  }
  return e;
}

ibr::Frame VideoEncoder::Source(const ibr::Camera& camera, bool anchor) {
  if (!source_) {
    ibr::Frame render(camera);
    renderer_.RenderFrame(&render);
    return render;
  }
  ibr::EncodedFrame e = anchor ? source_->EncodeIFrame(camera) : source_->Encode(camera);
  if (e.iframe) return *e.iframe;  // with its depth (normalized to the I-frames' quantum)
  return std::move(e.finalImage);
}

ibr::StatusOr<EncodedVideoFrame> VideoEncoder::Encode(const ibr::Camera& camera) {
  const VideoStreamInfo& info = state_.info();
  if (camera.width() != info.width || camera.height() != info.height)
    return Status(StatusCode::kInvalidArgument, "camera size differs from the stream's");
  auto t0 = Clock::now();
  VideoFrame f;
  f.frameIndex = nextIndex_++;
  f.camera = camera;
  f.key = f.frameIndex == 0;
  // Without the warp no depth is needed: plain AV1 sends none; nor while the camera moves slowly.
  const bool moving = previousCamera_ && CameraMotionDegrees(*previousCamera_, camera) >=
                                             settings_.warpMinDegrees;
  const bool useWarp = settings_.warp && (moving || settings_.warpMinDegrees <= 0);
  f.anchor = useWarp && (!state_.hasReference() || forceAnchor_ ||
                      sinceAnchor_ + 1 >= static_cast<uint32_t>(settings_.anchorEvery));
  f.warped = useWarp && state_.CanOffer(f.key);
  previousCamera_ = camera;
  ibr::Frame render = Source(camera, f.anchor);
  auto t1 = Clock::now();
  Warp warp = state_.PredictFor(f);
  auto t2 = Clock::now();
  std::vector<uint8_t> recon;
  if (rate_) IBR_RETURN_IF_ERROR(av1_->SetQuantizer(rate_->quantizer()));
  auto unit = av1_->Encode(ibr::RgbBytes(render),
                           f.warped ? std::span<const uint8_t>(warp.rgb) : std::span<const uint8_t>(),
                           f.key, &recon);
  if (!unit.ok()) return unit.status();
  f.unit = std::move(unit).value();
  if (f.anchor) {
    ibr::Frame depth = render;
    ibr::NormalizeIFrame(&depth, info.depthQuantum);
    if (depth_) {
      auto coded = EncodeLossyDepth(depth, info.depthQuantum, depth_.get());
      if (!coded.ok()) return coded.status();
      f.depth = std::move(coded).value();
    } else {
      f.depth = EncodeDepthPlane(depth, info.depthQuantum, Entropy::kZstd);
    }
  }
  EncodedVideoFrame out{f, FrameFromRgb(camera, recon), std::move(render), {}};
  out.frame.checksum = ibr::FrameChecksum(out.finalImage);
  if (settings_.maxError >= 0)
    out.correction = MakeCorrection(&out.finalImage, out.render, settings_.maxError);
  out.possibleHits = warp.possibleAt.size();
  IBR_RETURN_IF_ERROR(state_.Advance(out.frame, std::move(recon), std::move(warp)));
  sinceAnchor_ = f.anchor ? 0 : sinceAnchor_ + 1;
  forceAnchor_ = false;
  if (rate_) rate_->Update(out.frame.unit.size() + out.frame.depth.size(), out.frame.key);
  auto t3 = Clock::now();
  out.renderMs = Ms(t0, t1), out.warpMs = Ms(t1, t2), out.codeMs = Ms(t2, t3);
  return out;
}

ibr::StatusOr<std::unique_ptr<VideoDecoder>> VideoDecoder::Create(const VideoStreamInfo& info) {
  auto d = std::unique_ptr<VideoDecoder>(new VideoDecoder(info));
  IBR_RETURN_IF_ERROR(d->Reset());
  return d;
}

Status VideoDecoder::Reset() {
  const VideoStreamInfo& info = state_.info();
  auto coder = Av1Decoder::Create(info.width, info.height, info.layout);
  if (!coder.ok()) return coder.status();
  av1_ = std::move(coder).value();
  state_ = VideoState(info);
  started_ = false;
  return Status::Ok();
}

ibr::StatusOr<ibr::Frame> VideoDecoder::Preview(const ibr::Camera& camera, int step) const {
  return PreviewOf(state_.reference(), state_.previous(), state_.info(), camera, step);
}

VideoPreviewer VideoDecoder::Previewer() const {
  return VideoPreviewer(state_.info(), state_.reference(), state_.previous());
}

bool VideoDecoder::Continues(const VideoFrame& f) const {
  return started_ ? f.frameIndex == next_ : f.key;
}

ibr::StatusOr<ibr::Frame> VideoDecoder::Decode(const VideoFrame& f) {
  const std::string at = "frame " + std::to_string(f.frameIndex) + ": ";
  if (!Continues(f))
    return Status(StatusCode::kInvalidArgument, at + "not the next frame of the stream");
  if (f.warped && !state_.CanOffer(f.key))
    return Status(StatusCode::kCorrupt, at + "a warp where none can be");
  Warp warp = state_.PredictFor(f);
  auto rgb = av1_->Decode(f.unit, f.warped ? std::span<const uint8_t>(warp.rgb)
                                           : std::span<const uint8_t>());
  if (!rgb.ok()) return Status(rgb.status().code(), at + rgb.status().message());
  // The final image's RGB is the decoded RGB: its checksum without a copy of it.
  if (ibr::Crc32(rgb->data(), rgb->size()) != f.checksum)
    return Status(StatusCode::kCorrupt, at + "the final image's checksum differs (diverged)");
  ibr::Frame final = ColourFrameFromRgb(f.camera, *rgb);
  IBR_RETURN_IF_ERROR(state_.Advance(f, std::move(rgb).value(), std::move(warp)));
  started_ = true;
  next_ = f.frameIndex + 1;
  return final;
}

}  // namespace codec
