// Frames: the image planes R_M and R_I produce (color, depth) together with their camera.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "ibr/camera.h"

namespace ibr {

struct Rgba8 {
  uint8_t r = 0, g = 0, b = 0, a = 0;
  bool operator==(const Rgba8&) const = default;
};

// Depth of a background pixel (the ray met nothing visible).
inline constexpr float kBackgroundDepth = std::numeric_limits<float>::infinity();

// One rendered image. color is already composited over the background colour (alpha is the
// accumulated opacity, kept for inspection); depth is the camera depth defined by the renderer
// that made the frame (docs/renderer.md for R_M), +inf for background. Row-major, row 0 at top.
struct Frame {
  Camera camera;
  std::vector<Rgba8> color;
  std::vector<float> depth;

  explicit Frame(const Camera& cam)
      : camera(cam),
        color(static_cast<size_t>(cam.width()) * cam.height()),
        depth(static_cast<size_t>(cam.width()) * cam.height(), kBackgroundDepth) {}
  int width() const { return camera.width(); }
  int height() const { return camera.height(); }
  size_t PixelCount() const { return color.size(); }
};

}  // namespace ibr
