#include "codec/lookahead_video.h"

#include <chrono>
#include <string>

#include "ibr/checksum.h"
#include "ibr/image_metrics.h"
#include "ibr/stopwatch.h"

namespace codec {

using ibr::Status;
using ibr::StatusCode;

namespace {
using ibr::Clock;
using ibr::Ms;
}  // namespace

ibr::StatusOr<std::unique_ptr<LookaheadVideoEncoder>> LookaheadVideoEncoder::Create(
    const ibr::ModelRenderer& renderer, const VideoStreamInfo& info, const VideoSettings& s,
    int lookahead) {
  Av1Settings av1 = s.av1;
  av1.layout = info.layout;
  auto coder = Av1LookaheadEncoder::Create(info.width, info.height, av1, lookahead);
  if (!coder.ok()) return coder.status();
  auto decoder = Av1Decoder::Create(info.width, info.height, info.layout);
  if (!decoder.ok()) return decoder.status();
  auto e = std::unique_ptr<LookaheadVideoEncoder>(new LookaheadVideoEncoder(renderer, info));
  e->av1_ = std::move(coder).value();
  e->decoder_ = std::move(decoder).value();
  return e;
}

ibr::StatusOr<std::vector<EncodedVideoFrame>> LookaheadVideoEncoder::Encode(
    const ibr::Camera& camera) {
  if (camera.width() != info_.width || camera.height() != info_.height)
    return Status(StatusCode::kInvalidArgument, "camera size differs from the stream's");
  auto t0 = Clock::now();
  Pending p{camera, ibr::Frame(camera)};
  renderer_.RenderFrame(&p.render);
  auto t1 = Clock::now();
  p.renderMs = Ms(t0, t1);
  pending_.push_back(std::move(p));
  auto units = av1_->Push(ibr::RgbBytes(pending_.back().render));
  if (!units.ok()) return units.status();
  return Emit(std::move(units).value(), Ms(t1, Clock::now()));
}

ibr::StatusOr<std::vector<EncodedVideoFrame>> LookaheadVideoEncoder::Finish() {
  auto t0 = Clock::now();
  auto units = av1_->Flush();
  if (!units.ok()) return units.status();
  auto out = Emit(std::move(units).value(), Ms(t0, Clock::now()));
  if (out.ok() && !pending_.empty())
    return Status(StatusCode::kInternal, "AV1: the encoder kept frames back");
  return out;
}

ibr::StatusOr<std::vector<EncodedVideoFrame>> LookaheadVideoEncoder::Emit(
    std::vector<std::vector<uint8_t>> units, double codeMs) {
  std::vector<EncodedVideoFrame> out;
  for (auto& unit : units) {
    if (pending_.empty()) return Status(StatusCode::kInternal, "AV1: more units than frames");
    Pending p = std::move(pending_.front());
    pending_.pop_front();
    VideoFrame f;
    f.frameIndex = nextIndex_++;
    f.camera = p.camera;
    f.key = Av1IsKeyFrame(unit);
    if (f.key != (f.frameIndex == 0))
      return Status(StatusCode::kInternal, "AV1: a key frame where none was asked for");
    auto rgb = decoder_->Decode(unit, {});
    if (!rgb.ok()) return rgb.status();
    f.unit = std::move(unit);
    EncodedVideoFrame e{std::move(f), FrameFromRgb(p.camera, *rgb), std::move(p.render), {}};
    e.frame.checksum = ibr::FrameChecksum(e.finalImage);
    e.renderMs = p.renderMs;
    e.codeMs = codeMs / static_cast<double>(units.size());
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace codec
