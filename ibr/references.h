// Prediction from several references (the paper's future work 1; docs/prediction.md, "Two
// references"): a predicted frame names up to two cached I-frames, the first its primary. Both
// sides merge them by one rule and send no address: a pixel takes the primary's decision; where
// the primary leaves a possible hit, the second reference's decision; it stays a possible hit
// only when neither decides it.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "ibr/image_based_renderer.h"

namespace ibr {

// The I-frames a predicted frame is predicted from: `primary` first, then `second` if any.
struct References {
  References() = default;
  References(uint32_t p) : primary(p) {}  // NOLINT: one reference, as every frame had before
  References(uint32_t p, std::optional<uint32_t> s) : primary(p), second(s) {}
  uint32_t primary = 0;
  std::optional<uint32_t> second;
  int count() const { return second ? 2 : 1; }
  uint32_t operator[](int k) const { return k == 0 ? primary : *second; }
};

// R_I from `renderers` (the primary first; at least one, all of `out`'s size) merged as above.
// `stats` counts the merged classes and rules (each possible hit keeps the primary's rule) and
// every reference's walk steps.
void ExtractFromReferences(std::span<const ImageBasedRenderer* const> renderers,
                           ExtractedImage* out, PredictionStats* stats = nullptr);

}  // namespace ibr
