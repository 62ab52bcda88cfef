// The planned I-frame schedule over a known path (Schedule::kPlanned with ReferenceChoice::kBoth,
// issue 11 item 4): from each I-frame, the longest span whose every frame, predicted from the
// I-frames at both of its ends exactly as the encoder will predict it, keeps the policy's PSNR
// floor against its full render and its residual under the policy's threshold; so every
// predicted frame of the archive keeps the floor (a frame that cannot is an I-frame). Lengths
// are tried from kSpanLengths up to `iframeEvery`, shortest first, until one fails; when even
// the shortest fails the span is 1 (the next frame is an I-frame). The path's last frame closes
// the last span, so every frame between has an I-frame on both sides. The encoder predicts
// only; the planner renders: every frame of the path once in full (kept while its span is
// planned), each length tried its closing I-frame (handed to the encoder, `Take`, not rendered
// twice) and a prediction of each frame in it.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "ibr/encoder.h"

namespace ibr {

inline constexpr uint32_t kSpanLengths[] = {2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64, 96};

class SpanPlanner {
 public:
  // `renderer`, `cameras` must outlive this; `settings` are the encoder's.
  SpanPlanner(const ModelRenderer& renderer, const Box3& bounds, const EncoderSettings& settings,
              const std::vector<Camera>& cameras);
  // The length of the span that starts at the I-frame of path index `anchor` (its frame
  // `iframe`): the next I-frame is at anchor + length (past the path's end: no closing one).
  uint32_t Choose(uint32_t anchor, std::shared_ptr<const Frame> iframe);
  // The I-frame rendered for path index `index` while planning, if any; forgotten after.
  std::shared_ptr<const Frame> Take(uint32_t index);
  double planMs() const { return planMs_; }  // time spent planning so far
  int fullRenders() const { return fullRenders_; }

 private:
  bool SpanKeepsTheFloor(Encoder* scratch, uint32_t anchorId, uint32_t anchor, uint32_t length);
  const Frame& Truth(uint32_t index);  // the full render of path frame `index`, kept
  const ModelRenderer& renderer_;
  Box3 bounds_;
  EncoderSettings settings_;
  const std::vector<Camera>& cameras_;
  std::map<uint32_t, std::shared_ptr<const Frame>> rendered_;  // I-frames tried, by path index
  std::map<uint32_t, Frame> truth_;                            // full renders (colour only)
  double planMs_ = 0;
  int fullRenders_ = 0;
};

}  // namespace ibr
