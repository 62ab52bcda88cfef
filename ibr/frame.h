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

// An I-frame's depth is kept in multiples of this (2^-6 mm: far below any voxel, so prediction
// does not notice, and exact in float up to 2^18 mm), so the codec can store it losslessly.
inline constexpr double kDepthQuantum = 1.0 / 64.0;

// Makes a rendered frame an I-frame as every decoder will hold it: depth rounded to the
// quantum (clamped to [0, 2^24 quanta]), alpha 255 where depth is finite and 0 elsewhere.
void NormalizeIFrame(Frame* frame);

// The final image a viewer shows: R, G, B bytes in scanline order (alpha dropped).
std::vector<uint8_t> RgbBytes(const Frame& frame);

}  // namespace ibr
