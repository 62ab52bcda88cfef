#include "ibr/encoder.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include <tbb/parallel_for.h>

#include "ibr/checksum.h"
#include "ibr/decoder.h"
#include "ibr/stopwatch.h"

namespace ibr {

namespace {
using ibr::Clock;
using ibr::Ms;
}  // namespace

Encoder::Encoder(const ModelRenderer& renderer, const Box3& bounds, const EncoderSettings& settings)
    : renderer_(renderer),
      bounds_(bounds),
      settings_(settings),
      cache_(settings.policy.cachedIFrames) {
  settings_.prediction.background = renderer.background();
}

std::shared_ptr<Frame> Encoder::RenderIFrame(const Camera& camera) const {
  auto frame = std::make_shared<Frame>(camera);
  if (settings_.prediction.frontRule) frame->front.assign(frame->PixelCount(), kBackgroundDepth);
  renderer_.RenderFrame(frame.get());
  // The I-frame predicts as a decoder rebuilds it from a lossless archive: with object ids only
  // when the rules use them (the stream then carries them).
  if (!settings_.prediction.objectIds) frame->objectId.clear();
  NormalizeIFrame(frame.get(), settings_.depthQuantum);
  if (settings_.transformIFrame) settings_.transformIFrame(frame.get());
  return frame;
}

EncodedFrame Encoder::EncodeIFrame(const Camera& camera) {
  auto t0 = Clock::now();
  EncodedFrame out = AddIFrame(RenderIFrame(camera));
  out.totalMs = out.residualMs = Ms(t0, Clock::now());
  return out;
}

EncodedFrame Encoder::AddIFrame(std::shared_ptr<const Frame> frame) {
  auto t0 = Clock::now();
  EncodedFrame out(frame->camera, *frame);
  out.type = FrameType::kIFrame;
  out.referenceId = nextId_++;
  out.iframe = frame;
  out.checksum = FrameChecksum(*frame);
  cache_.Add(out.referenceId, frame, bounds_, settings_.prediction);
  sinceIFrame_ = 0;
  residualSinceIFrame_ = 0;
  out.totalMs = out.residualMs = Ms(t0, Clock::now());
  return out;
}

EncodedFrame Encoder::EncodePredicted(const Camera& camera) {
  if (cache_.empty()) return EncodeIFrame(camera);  // nothing to predict from yet
  return EncodePredicted(camera, References(cache_.newestId()));
}

EncodedFrame Encoder::EncodePredicted(const Camera& camera, const References& refs) {
  auto t0 = Clock::now();
  const ImageBasedRenderer* renderers[2] = {nullptr, nullptr};
  if (auto missing = cache_.FindRenderers(refs, renderers)) {
    // A caller's bug: PathEncoder chooses only cached I-frames.
    std::fprintf(stderr, "ibr::Encoder: reference %u is not cached\n", *missing);
    std::abort();
  }
  ExtractedImage extracted(camera);
  PredictionStats stats;
  ExtractFromReferences(std::span(renderers, refs.count()), &extracted, &stats);
  auto t1 = Clock::now();
  std::vector<uint32_t> order = PossibleHitsInScanlineOrder(extracted);
  std::vector<PixelRequest> requests(order.size());
  const bool hints = settings_.hintMargin >= 0;
  for (size_t n = 0; n < order.size(); ++n) {
    float hint =
        hints ? std::max(0.0f, extracted.hints[order[n]] - static_cast<float>(settings_.hintMargin))
              : 0.0f;
    requests[n] = {order[n], hint};
  }
  renderer_.RenderPixels(requests, &extracted.frame);
  EncodedFrame out(camera, std::move(extracted.frame));
  out.type = FrameType::kPredicted;
  out.referenceId = refs.primary;
  out.secondReferenceId = refs.second;
  out.residual.resize(order.size() * 3);
  for (size_t n = 0; n < order.size(); ++n) {
    const Rgba8& c = out.finalImage.color[order[n]];
    out.residual[3 * n] = c.r;
    out.residual[3 * n + 1] = c.g;
    out.residual[3 * n + 2] = c.b;
    // The final image holds exactly what the decoder can rebuild (decoder.cc).
    out.finalImage.color[order[n]].a = 255;
    out.finalImage.depth[order[n]] = kBackgroundDepth;
  }
  out.checksum = FrameChecksum(out.finalImage);
  out.classes = std::move(extracted.classes);
  out.rules = std::move(extracted.rules);
  out.order = std::move(order);
  out.residualPixels = out.order.size();
  out.walkSteps = stats.walkSteps;
  for (int c = 0; c < 3; ++c) out.classPixels[c] = stats.pixels[c];
  for (int r = 0; r < static_cast<int>(PossibleHitRule::kCount); ++r)
    out.possibleByRule[r] = stats.possibleByRule[r];
  auto t2 = Clock::now();
  out.predictMs = Ms(t0, t1);
  out.residualMs = Ms(t1, t2);
  out.totalMs = Ms(t0, t2);
  ++sinceIFrame_;
  residualSinceIFrame_ += static_cast<double>(out.residualPixels);
  return out;
}

bool Encoder::CycleEnds() const {
  const ReferencePolicy& p = settings_.policy;
  if (cache_.empty() || sinceIFrame_ + 1 >= std::max(1, p.iframeEvery)) return true;
  if (p.schedule != Schedule::kCost || sinceIFrame_ == 0) return false;
  // The cycle's average cost per frame (its I-frame and residuals) against the last frame's.
  const double iframe = p.iframeCost * static_cast<double>(lastPixels_);
  const double average = (iframe + residualSinceIFrame_) / (sinceIFrame_ + 1);
  return static_cast<double>(lastResidual_) > average;
}

EncodedFrame Encoder::Encode(const Camera& camera) {
  lastPixels_ = static_cast<uint64_t>(camera.width()) * camera.height();
  if (CycleEnds()) return EncodeIFrame(camera);
  EncodedFrame predicted = EncodePredicted(camera);
  double fraction =
      static_cast<double>(predicted.residualPixels) / camera.width() / camera.height();
  if (fraction > settings_.policy.residualThreshold) {
    EncodedFrame iframe = EncodeIFrame(camera);
    iframe.totalMs += predicted.totalMs;  // the wasted prediction is part of the cost
    return iframe;
  }
  lastResidual_ = predicted.residualPixels;
  return predicted;
}

}  // namespace ibr
