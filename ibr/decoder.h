// The decoder (client side): the same R_I on the same I-frame, taking residual samples in
// order. Needs no volume and no model renderer.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <span>

#include "ibr/iframe_cache.h"
#include "ibr/image_based_renderer.h"
#include "ibr/reference_policy.h"
#include "ibr/references.h"
#include "ibr/status.h"

namespace ibr {

class Decoder {
 public:
  Decoder(const Box3& bounds, const PredictionSettings& settings, int cachedIFrames = 4);
  // Keeps an I-frame (evicting the oldest beyond the cache size).
  void AddIFrame(uint32_t id, std::shared_ptr<const Frame> iframe);
  bool HasIFrame(uint32_t id) const;
  const Frame* FindIFrame(uint32_t id) const;  // nullptr when not cached
  // Rebuilds a predicted frame from its references (ibr/references.h). Fails kNotFound for an
  // unknown reference, kCorrupt when the
  // residual does not hold exactly 3 bytes per possible hit or when the final image's checksum
  // differs from `checksum` (the decoder diverged: it says so instead of showing a wrong picture).
  StatusOr<Frame> DecodePredicted(const References& references, const Camera& camera,
                                  std::span<const uint8_t> residual, uint32_t checksum,
                                  ExtractedImage* extracted = nullptr) const;

  // The same in two steps, for residual coders that predict from the image being rebuilt:
  // Predict runs R_I (kNotFound for an unknown reference); Compose fills the possible hits in
  // scanline order and checks the checksum.
  struct Prediction {
    ExtractedImage extracted;
    std::vector<uint32_t> order;  // possible-hit pixels in scanline order
  };
  StatusOr<Prediction> Predict(const References& references, const Camera& camera) const;
  // The same for a camera of another size than the I-frames' (a coarse preview; a stored frame
  // must have its I-frames' size, which Predict checks).
  StatusOr<Prediction> PredictAnySize(const References& references, const Camera& camera) const;
  StatusOr<Frame> Compose(Prediction prediction, std::span<const uint8_t> residual,
                          uint32_t checksum) const;

 private:
  Box3 bounds_;
  PredictionSettings settings_;
  IFrameCache cache_;
};

// Shared by both sides: the possible-hit pixels of an extracted image in scanline order,
// counted per row then prefix-summed, so the order never depends on scheduling.
std::vector<uint32_t> PossibleHitsInScanlineOrder(const ExtractedImage& extracted);

}  // namespace ibr
