#include "ui/frame_image.h"

#include <algorithm>
#include <cmath>

namespace ui {

QImage FrameToImage(const ibr::Frame& frame) {
  QImage image(frame.width(), frame.height(), QImage::Format_RGB888);
  for (int y = 0; y < frame.height(); ++y) {
    uchar* row = image.scanLine(y);
    for (int x = 0; x < frame.width(); ++x) {
      const ibr::Rgba8& c = frame.color[static_cast<size_t>(y) * frame.width() + x];
      row[3 * x] = c.r;
      row[3 * x + 1] = c.g;
      row[3 * x + 2] = c.b;
    }
  }
  return image;
}

QImage DepthToImage(const ibr::Frame& frame) {
  float lo = INFINITY, hi = -INFINITY;
  for (float d : frame.depth)
    if (std::isfinite(d)) {
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
  QImage image(frame.width(), frame.height(), QImage::Format_Grayscale8);
  for (int y = 0; y < frame.height(); ++y) {
    uchar* row = image.scanLine(y);
    for (int x = 0; x < frame.width(); ++x) {
      float d = frame.depth[static_cast<size_t>(y) * frame.width() + x];
      if (!std::isfinite(d)) {
        row[x] = 0;
      } else {
        float t = hi > lo ? (d - lo) / (hi - lo) : 0.0f;
        row[x] = static_cast<uchar>(255.0f - 200.0f * t);
      }
    }
  }
  return image;
}

}  // namespace ui
