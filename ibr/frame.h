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
// that made the frame (docs/renderer.md for R_M), +inf for background; a final image that a video
// decoder shows carries no depth (depth empty). Row-major, row 0 at top.
struct Frame {
  Camera camera;
  std::vector<Rgba8> color;
  std::vector<float> depth;
  // Optional (empty unless asked for): where each ray first met anything visible, camera depth.
  std::vector<float> front;
  // Optional (R_M fills it only when its scene has surfaces): what the pixel's depth lies on,
  // 0 the volume (or nothing), s + 1 the scene's surface s (the paper's object id).
  std::vector<uint16_t> objectId;

  explicit Frame(const Camera& cam)
      : camera(cam),
        color(static_cast<size_t>(cam.width()) * cam.height()),
        depth(static_cast<size_t>(cam.width()) * cam.height(), kBackgroundDepth) {}
  // A colour-only frame (depth empty): what a decoder that holds no depth shows.
  struct ColourOnly {};
  Frame(const Camera& cam, ColourOnly)
      : camera(cam), color(static_cast<size_t>(cam.width()) * cam.height()) {}
  int width() const { return camera.width(); }
  int height() const { return camera.height(); }
  size_t PixelCount() const { return color.size(); }
};

// An I-frame's depth is kept in multiples of a quantum, so the codec can store it losslessly
// and every decoder holds the same I-frame. The quantum is a power of two from 2^-6 to 1 mm
// (exact in float), chosen by the encoder and carried in the stream's header. The default,
// 1/8 mm, is the smallest total of bits measured on the sample head (docs/format.md): coarser
// depth costs residual pixels, finer depth costs depth bits; both are far below a voxel.
inline constexpr double kDefaultDepthQuantum = 1.0 / 8.0;
inline constexpr double kFinestDepthQuantum = 1.0 / 64.0;  // archives before the choice existed
bool IsValidDepthQuantum(double quantum);

// An I-frame's front plane lies in front of its depth by whole steps of this (mm, or one quantum
// when the quantum is coarser): a conservative front that codes cheaply. Measured on the ch2
// orbit (docs/prediction.md): steps of 1/8, 0.5, 2 and 8 mm cost 1.59, 1.47, 1.36 and 1.33 bpp
// for 6.20, 6.21, 6.26 and 6.45 % residual.
inline constexpr double kFrontGapStep = 2.0;

// Makes a rendered frame an I-frame as every decoder will hold it: depth rounded to the
// quantum (clamped to [0, 2^24 quanta]), alpha 255 where depth is finite and 0 elsewhere; the
// front plane, if any, floored to the quantum and then to whole kFrontGapStep in front of the
// depth.
void NormalizeIFrame(Frame* frame, double quantum);

// The final image a viewer shows: R, G, B bytes in scanline order (alpha dropped).
std::vector<uint8_t> RgbBytes(const Frame& frame);

}  // namespace ibr
