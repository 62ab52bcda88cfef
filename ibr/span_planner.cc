#include "ibr/span_planner.h"

#include <algorithm>

#include "ibr/image_metrics.h"
#include "ibr/stopwatch.h"

namespace ibr {

SpanPlanner::SpanPlanner(const ModelRenderer& renderer, const Box3& bounds,
                         const EncoderSettings& settings, const std::vector<Camera>& cameras)
    : renderer_(renderer), bounds_(bounds), settings_(settings), cameras_(cameras) {
  // The scratch encoders keep every I-frame tried for a span (the anchor stays cached).
  settings_.policy.cachedIFrames = static_cast<int>(std::size(kSpanLengths)) + 1;
}

bool SpanPlanner::SpanKeepsTheFloor(Encoder* scratch, uint32_t anchorId, uint32_t anchor,
                                    uint32_t length) {
  const uint32_t closing = anchor + length;
  std::shared_ptr<const Frame>& iframe = rendered_[closing];
  if (!iframe) {
    iframe = scratch->RenderIFrame(cameras_[closing]);
    ++fullRenders_;
  }
  const uint32_t closingId = scratch->AddIFrame(iframe).referenceId;
  // Every frame of the span, the middle first (the farthest from both ends: the likeliest to
  // fail), predicted as the encoder will: the nearer I-frame first, the anchor on a tie.
  std::vector<uint32_t> order{anchor + length / 2};
  for (uint32_t k = anchor + 1; k < closing; ++k)
    if (k != order[0]) order.push_back(k);
  for (uint32_t k : order) {
    const References refs = closing - k < k - anchor ? References(closingId, anchorId)
                                                     : References(anchorId, closingId);
    const EncodedFrame predicted = scratch->EncodePredicted(cameras_[k], refs);
    const double residual = static_cast<double>(predicted.residualPixels) /
                            static_cast<double>(predicted.finalImage.PixelCount());
    if (residual > settings_.policy.residualThreshold ||
        Psnr(predicted.finalImage, Truth(k)) < settings_.policy.minPsnr)
      return false;
  }
  return true;
}

const Frame& SpanPlanner::Truth(uint32_t index) {
  auto it = truth_.find(index);
  if (it != truth_.end()) return it->second;
  Frame f(cameras_[index]);
  renderer_.RenderFrame(&f);
  ++fullRenders_;
  f.depth = {};  // PSNR needs the colours only
  f.front = {};
  return truth_.emplace(index, std::move(f)).first->second;
}

uint32_t SpanPlanner::Choose(uint32_t anchor, std::shared_ptr<const Frame> iframe) {
  auto t0 = Clock::now();
  rendered_.erase(rendered_.begin(), rendered_.upper_bound(anchor));  // behind the path now
  truth_.erase(truth_.begin(), truth_.upper_bound(anchor));
  Encoder scratch(renderer_, bounds_, settings_);
  const uint32_t anchorId = scratch.AddIFrame(std::move(iframe)).referenceId;
  // Frames after the anchor: a span never passes the path's last frame, which closes the last
  // span (so every frame has an I-frame on both sides).
  const uint64_t remaining = cameras_.size() - 1 - std::min<uint64_t>(anchor, cameras_.size() - 1);
  const uint32_t longest = static_cast<uint32_t>(std::max(1, settings_.policy.iframeEvery));
  uint32_t chosen = 1;
  for (uint32_t length : kSpanLengths) {
    if (length > longest) break;
    const uint32_t tried = static_cast<uint32_t>(std::min<uint64_t>(length, remaining));
    if (tried <= chosen || !SpanKeepsTheFloor(&scratch, anchorId, anchor, tried)) break;
    chosen = tried;
  }
  planMs_ += Ms(t0, Clock::now());
  return chosen;
}

std::shared_ptr<const Frame> SpanPlanner::Take(uint32_t index) {
  auto it = rendered_.find(index);
  if (it == rendered_.end()) return nullptr;
  std::shared_ptr<const Frame> f = std::move(it->second);
  rendered_.erase(it);
  return f;
}

}  // namespace ibr
