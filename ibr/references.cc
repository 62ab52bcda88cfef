#include "ibr/references.h"

namespace ibr {

void ExtractFromReferences(std::span<const ImageBasedRenderer* const> renderers,
                           ExtractedImage* out, PredictionStats* stats) {
  PredictionStats walk;
  renderers[0]->Extract(out, &walk);
  for (size_t r = 1; r < renderers.size(); ++r) renderers[r]->Refine(out, &walk);
  if (!stats) return;
  uint64_t counts[3] = {0, 0, 0};
  uint64_t byRule[static_cast<int>(PossibleHitRule::kCount)] = {};
  for (size_t i = 0; i < out->classes.size(); ++i) {
    ++counts[static_cast<int>(out->classes[i])];
    ++byRule[static_cast<int>(out->rules[i])];
  }
  for (int c = 0; c < 3; ++c) stats->pixels[c] += counts[c];
  for (int c = 1; c < static_cast<int>(PossibleHitRule::kCount); ++c)
    stats->possibleByRule[c] += byRule[c];
  stats->walkSteps += walk.walkSteps;
}

}  // namespace ibr
