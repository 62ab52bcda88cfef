// The model-renderer interface R_M that the IBR encoder calls; volume/ implements it.
#pragma once

#include <cstdint>
#include <span>

#include "ibr/frame.h"

namespace ibr {

// One pixel of a pixel-list render: its index in the frame (y * width + x) and, optionally,
// the camera depth where the image-based renderer suggests the search start (0 = from the near
// end of the ray).
struct PixelRequest {
  uint32_t index = 0;
  float depthHint = 0.0f;
};

class ModelRenderer {
 public:
  virtual ~ModelRenderer() = default;
  // Renders every pixel of frame->camera into frame.
  virtual void RenderFrame(Frame* frame) const = 0;
  // Renders only the listed pixels of frame->camera, writing color and depth at their indices.
  // A pixel renders bit-identically to the same pixel of RenderFrame when no hint is used.
  virtual void RenderPixels(std::span<const PixelRequest> pixels, Frame* frame) const = 0;
  // The colour of a pixel that shows nothing (alpha 0), as RenderFrame writes it.
  virtual Rgba8 background() const = 0;
};

}  // namespace ibr
