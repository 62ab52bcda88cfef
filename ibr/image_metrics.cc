#include "ibr/image_metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace ibr {

int MaxChannelError(const Frame& a, const Frame& b) {
  int worst = 0;
  for (size_t p = 0; p < a.PixelCount() && p < b.PixelCount(); ++p) {
    const Rgba8 x = a.color[p], y = b.color[p];
    worst = std::max({worst, std::abs(x.r - y.r), std::abs(x.g - y.g), std::abs(x.b - y.b)});
  }
  return worst;
}

double Psnr(const Frame& a, const Frame& b) {
  uint64_t sum = 0;
  const size_t n = std::min(a.PixelCount(), b.PixelCount());
  for (size_t i = 0; i < n; ++i) {
    int dr = a.color[i].r - b.color[i].r, dg = a.color[i].g - b.color[i].g,
        db = a.color[i].b - b.color[i].b;
    sum += static_cast<uint64_t>(dr * dr + dg * dg + db * db);
  }
  if (sum == 0) return std::numeric_limits<double>::infinity();
  double mse = static_cast<double>(sum) / (3.0 * n);
  return 10.0 * std::log10(255.0 * 255.0 / mse);
}

}  // namespace ibr

namespace ibr {

uint64_t LostToBackground(const std::vector<PixelClass>& classes, const Frame& truth,
                          int minChannel) {
  uint64_t lost = 0;
  const size_t n = std::min(classes.size(), truth.PixelCount());
  for (size_t i = 0; i < n; ++i) {
    const Rgba8 c = truth.color[i];
    if (classes[i] == PixelClass::kDefiniteMiss && std::max({c.r, c.g, c.b}) > minChannel) ++lost;
  }
  return lost;
}

bool ColorAtHint(const Frame& reference, const Camera& target, int x, int y, float hint, Rgba8* c) {
  if (!(hint > 0)) return false;
  const Vec3 p = target.eye() + target.RayDirection(x + 0.5, y + 0.5) * static_cast<double>(hint);
  double px, py;
  if (!reference.camera.Project(p, &px, &py) ||
      !(px >= 0 && py >= 0 && px < reference.width() && py < reference.height()))
    return false;
  const size_t j = static_cast<size_t>(py) * reference.width() + static_cast<size_t>(px);
  if (reference.depth[j] == kBackgroundDepth) return false;
  *c = reference.color[j];
  c->a = 255;
  return true;
}

Frame FillPossibleHits(const ExtractedImage& extracted, const Frame* reference,
                       const Frame* previous) {
  Frame f = extracted.frame;
  const int w = f.width(), h = f.height();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (extracted.classes[i] != PixelClass::kPossibleHit) continue;
      if (reference && ColorAtHint(*reference, f.camera, x, y, extracted.hints[i], &f.color[i])) {
        continue;
      } else if (previous) {  // what the client shows now, at the same place in the image
        const int pw = previous->width(), ph = previous->height();
        f.color[i] = previous->color[static_cast<size_t>(std::min(ph - 1, y * ph / h)) * pw +
                                     std::min(pw - 1, x * pw / w)];
      } else if (x > 0) {
        f.color[i] = f.color[i - 1];
      } else if (y > 0) {
        f.color[i] = f.color[i - w];
      }
    }
  return f;
}

CameraPose CoarsePose(const Camera& camera, int step) {
  CameraPose pose = camera.pose();
  pose.width = (pose.width + step - 1) / step;
  pose.height = (pose.height + step - 1) / step;
  return pose;
}

StatusOr<Frame> CoarsePreview(const Camera& camera, int step,
                              const std::function<StatusOr<Frame>(const Camera&)>& preview) {
  if (step <= 1) return preview(camera);
  auto coarse = Camera::FromPose(CoarsePose(camera, step));
  if (!coarse.ok()) return coarse.status();
  auto frame = preview(*coarse);
  if (!frame.ok()) return frame.status();
  return Enlarged(*frame, camera, step);
}

Frame Enlarged(const Frame& coarse, const Camera& camera, int step) {
  Frame out(camera);
  const int cw = coarse.width(), ch = coarse.height();
  for (int y = 0; y < camera.height(); ++y) {
    const Rgba8* row = &coarse.color[static_cast<size_t>(std::min(y / step, ch - 1)) * cw];
    Rgba8* dst = &out.color[static_cast<size_t>(y) * camera.width()];
    for (int x = 0; x < camera.width(); ++x) dst[x] = row[std::min(x / step, cw - 1)];
  }
  return out;
}

}  // namespace ibr
