#include "ibr/frame.h"

#include <algorithm>
#include <cmath>

namespace ibr {

void NormalizeIFrame(Frame* f) {
  for (size_t i = 0; i < f->PixelCount(); ++i) {
    const float d = f->depth[i];
    if (std::isfinite(d)) {
      const double k = std::clamp(std::nearbyint(d / kDepthQuantum), 0.0, 16777215.0);
      f->depth[i] = static_cast<float>(k * kDepthQuantum);
      f->color[i].a = 255;
    } else {
      f->depth[i] = kBackgroundDepth;
      f->color[i].a = 0;
    }
  }
}

}  // namespace ibr
