#include "ibr/image_metrics.h"

#include <cmath>
#include <limits>

namespace ibr {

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
