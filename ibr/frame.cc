#include "ibr/frame.h"

#include <algorithm>
#include <cmath>

namespace ibr {

bool IsValidDepthQuantum(double q) {
  for (double p = kFinestDepthQuantum; p <= 1.0; p *= 2)
    if (q == p) return true;
  return false;
}

void NormalizeIFrame(Frame* f, double quantum) {
  for (size_t i = 0; i < f->PixelCount(); ++i) {
    const float d = f->depth[i];
    if (std::isfinite(d)) {
      const double k = std::clamp(std::nearbyint(d / quantum), 0.0, 16777215.0);
      f->depth[i] = static_cast<float>(k * quantum);
      f->color[i].a = 255;
      if (!f->front.empty()) {
        // The gap to the depth, in quanta, rounded up to whole steps: only nearer (safer).
        const double step = std::max(1.0, kFrontGapStep / quantum);
        const double kf = std::clamp(std::floor(f->front[i] / quantum), 0.0, k);
        const double gap = std::ceil((k - kf) / step) * step;
        f->front[i] = static_cast<float>(std::max(0.0, k - gap) * quantum);
      }
    } else {
      if (!f->front.empty()) f->front[i] = kBackgroundDepth;
      f->depth[i] = kBackgroundDepth;
      f->color[i].a = 0;
    }
  }
}

std::vector<uint8_t> RgbBytes(const Frame& f) {
  std::vector<uint8_t> rgb(f.PixelCount() * 3);
  for (size_t i = 0; i < f.PixelCount(); ++i) {
    rgb[3 * i] = f.color[i].r;
    rgb[3 * i + 1] = f.color[i].g;
    rgb[3 * i + 2] = f.color[i].b;
  }
  return rgb;
}

}  // namespace ibr
