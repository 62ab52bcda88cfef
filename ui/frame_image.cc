#include "ui/frame_image.h"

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

}  // namespace ui
