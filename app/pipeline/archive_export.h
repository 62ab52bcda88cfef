// Writing one encoded frame to an archive, with the error-bounded layer when asked: the one
// place encode, simulate and compare share.
#pragma once

#include <algorithm>
#include <cstdint>

#include "codec/archive.h"
#include "codec/plane_coder.h"
#include "ibr/encoder.h"

namespace app {

struct ExportedFrame {
  uint64_t frameBytes = 0;       // the IFRM/PFRM chunk
  uint64_t correctionBytes = 0;  // the CORR chunk (0: none needed or not asked)
  uint32_t correctedPixels = 0;
  uint64_t correctionAlternativeBytes = 0;  // what the other correction coding would have cost
  uint32_t shownChecksum = 0;  // of what a decoder shows: corrected, or the final image
};

// The error-bounded mode's residual step: the largest whose rounding stays within E (2E + 1, at
// most codec::kMaxColorStep); 1 (exact) without the mode.
inline int ResidualStep(int maxError) {
  return maxError > 0 ? std::min(2 * maxError + 1, codec::kMaxColorStep) : 1;
}

// `truth` (the full render of the frame) and `maxError` >= 0 ask for the error-bounded layer:
// every pixel that would differ from `truth` by more than maxError is corrected; the residual is
// rounded to ResidualStep(maxError) first (its values stay colours: no decoder change).
ibr::StatusOr<ExportedFrame> WriteFrame(
    codec::ArchiveWriter* writer, uint32_t index, const ibr::EncodedFrame& frame, int iframeStep,
    codec::PlaneCoding planeCoding, const ibr::Frame* truth = nullptr, int maxError = -1,
    codec::ResidualCoder coder = codec::ResidualCoder::kPredictedZstd);

}  // namespace app
