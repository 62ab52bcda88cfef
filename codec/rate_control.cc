#include "codec/rate_control.h"

#include <algorithm>
#include <cmath>

namespace codec {

namespace {
// AV1's bytes halve about every 8 steps of the 0..63 quantizer (measured on ch2 at 256x256 and
// 512x512: quality 16, 24, 32, 40 give 0.55, 0.34, 0.17, 0.09 bits per pixel); half of that
// correction a frame keeps the loop from
// oscillating. The average of recent frames' bytes is kept at the current quantizer by the same
// model.
constexpr double kStepsPerHalving = 8.0, kGain = 0.5;
// What the bucket owes is paid back over this many frames, and it never owes more than that many
// frames' budget; its credit is at most one frame's (a still camera's tiny frames must not buy a
// burst later).
constexpr double kPayback = 8.0, kMaxCredit = 1.0;
// Frames below this fraction of what is wanted are a still camera's: the budget is not what
// limits them, so the quantizer is not lowered (it would make the first frame after them burst).
constexpr double kStill = 0.1;
constexpr int kMinQuantizer = 4, kMaxQuantizer = 63, kMaxStep = 4;
}  // namespace

RateController::RateController(double targetBytes, int quantizer)
    : target_(std::max(1.0, targetBytes)),
      quantizer_(std::clamp(quantizer, kMinQuantizer, kMaxQuantizer)) {}

void RateController::Update(size_t bytes, bool key) {
  const double b = static_cast<double>(bytes);
  bucket_ = std::clamp(bucket_ + b - target_, -kMaxCredit * target_, kPayback * target_);
  if (!key) {
    average_ = seen_ ? 0.7 * average_ + 0.3 * b : b;
    seen_ = true;
  }
  if (!seen_) return;
  // The next frames should cost the budget less what the bucket owes, spread over kPayback.
  const double want = std::max(0.1 * target_, target_ - bucket_ / kPayback);
  const double step = kGain * kStepsPerHalving * std::log2(std::max(1.0, average_) / want);
  int rounded = std::clamp(static_cast<int>(std::lround(step)), -kMaxStep, kMaxStep);
  if (rounded < 0 && b < kStill * want) rounded = 0;
  const int next = std::clamp(quantizer_ + rounded, kMinQuantizer, kMaxQuantizer);
  // The average now stands for frames at the new quantizer (the same model).
  average_ *= std::exp2(-(next - quantizer_) / kStepsPerHalving);
  quantizer_ = next;
}

}  // namespace codec
