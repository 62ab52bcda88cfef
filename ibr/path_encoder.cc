#include "ibr/path_encoder.h"

#include <algorithm>

namespace ibr {

PathEncoder::PathEncoder(Encoder& encoder, std::vector<Camera> cameras)
    : encoder_(encoder),
      cameras_(std::move(cameras)),
      both_(encoder.settings().policy.references == ReferenceChoice::kBoth &&
            encoder.settings().policy.cachedIFrames >= 2) {
  if (both_ && encoder.settings().policy.schedule == Schedule::kPlanned)
    planner_ = std::make_unique<SpanPlanner>(encoder.renderer(), encoder.bounds(),
                                             encoder.settings(), cameras_);
}

// The next span: its closing I-frame first, then the frames before it in display order.
bool PathEncoder::PlanSpan() {
  const uint64_t n = cameras_.size();
  if (!before_) {
    if (n == 0) return false;
    queue_ = {0};
    return true;
  }
  if (after_) before_ = after_;
  after_.reset();
  closing_.reset();
  if (spanEnd_ + 1 >= n) return false;
  uint64_t length = static_cast<uint64_t>(std::max(1, encoder_.settings().policy.iframeEvery));
  if (planner_ && before_->index == spanEnd_) {  // (else an I-frame the cache forced: fixed)
    const double before = planner_->planMs();
    length = planner_->Choose(before_->index, before_->frame);
    planMs_ += planner_->planMs() - before;
  }
  const uint64_t end = spanEnd_ + length;
  if (end < n) {
    closing_ = static_cast<uint32_t>(end);
    queue_.push_back(*closing_);
  }
  for (uint64_t k = spanEnd_ + 1; k < std::min(end, n); ++k)
    queue_.push_back(static_cast<uint32_t>(k));
  spanEnd_ = static_cast<uint32_t>(std::min(end, n - 1));
  return true;
}

PathFrame PathEncoder::EncodeInSpan(uint32_t index) {
  const Camera& camera = cameras_[index];
  if (!before_ || index == closing_) {
    std::shared_ptr<const Frame> tried = planner_ ? planner_->Take(index) : nullptr;
    EncodedFrame f = tried ? encoder_.AddIFrame(std::move(tried)) : encoder_.EncodeIFrame(camera);
    f.totalMs += planMs_;  // the planning that chose it
    planMs_ = 0;
    (before_ ? after_ : before_) = Anchor{index, f.referenceId, f.iframe};
    addedAfterClosing_ = 0;
    return {index, std::move(f)};
  }
  References refs(before_->id);
  if (after_)
    refs = after_->index - index < index - before_->index ? References(after_->id, before_->id)
                                                          : References(before_->id, after_->id);
  EncodedFrame f = encoder_.EncodePredicted(camera, refs);
  const double fraction = static_cast<double>(f.residualPixels) / camera.width() / camera.height();
  if (fraction <= encoder_.settings().policy.residualThreshold) return {index, std::move(f)};
  EncodedFrame iframe = encoder_.EncodeIFrame(camera);
  iframe.totalMs += f.totalMs;  // the wasted prediction is part of the cost
  before_ = Anchor{index, iframe.referenceId, iframe.iframe};
  // The cache keeps the newest I-frames: after `capacity` more, the span's closing one is gone.
  if (after_ && ++addedAfterClosing_ >= encoder_.settings().policy.cachedIFrames) after_.reset();
  return {index, std::move(iframe)};
}

std::optional<PathFrame> PathEncoder::Next() {
  if (!both_) {
    if (next_ >= cameras_.size()) return std::nullopt;
    const uint32_t i = next_++;
    return PathFrame{i, encoder_.Encode(cameras_[i])};
  }
  if (queue_.empty() && !PlanSpan()) return std::nullopt;
  const uint32_t index = queue_.front();
  queue_.pop_front();
  return EncodeInSpan(index);
}

}  // namespace ibr
