#include "app/pipeline/archive_export.h"

#include <optional>

#include "ibr/checksum.h"

namespace app {

namespace {
// The error-bounded mode's residual (the possible hits' R_M colours) rounded to steps of
// ResidualStep(E): no pixel moves by more than E, and the values stay colours, so a decoder
// needs nothing new; the final image and its checksum follow them.
void QuantizeResidual(int maxError, ibr::EncodedFrame* f) {
  codec::QuantizeBytes(f->residual, ResidualStep(maxError));
  for (size_t k = 0; k < f->order.size(); ++k) {
    ibr::Rgba8& c = f->finalImage.color[f->order[k]];
    c.r = f->residual[3 * k], c.g = f->residual[3 * k + 1], c.b = f->residual[3 * k + 2];
  }
  f->checksum = ibr::FrameChecksum(f->finalImage);
}
}  // namespace

ibr::StatusOr<ExportedFrame> WriteFrame(codec::ArchiveWriter* writer, uint32_t index,
                                        const ibr::EncodedFrame& frame, int iframeStep,
                                        codec::PlaneCoding planeCoding, const ibr::Frame* truth,
                                        int maxError, codec::ResidualCoder coder) {
  ExportedFrame out;
  std::optional<ibr::EncodedFrame> quantized;
  if (truth && ResidualStep(maxError) > 1 && frame.type == ibr::FrameType::kPredicted) {
    quantized.emplace(frame);
    QuantizeResidual(maxError, &*quantized);
  }
  const ibr::EncodedFrame& enc = quantized ? *quantized : frame;
  ibr::Status st = enc.type == ibr::FrameType::kIFrame
                       ? writer->AddIFrame(index, enc.referenceId, *enc.iframe, enc.checksum,
                                           iframeStep, planeCoding)
                       : writer->AddPredicted(index, enc.references(), enc.finalImage, enc.order,
                                              enc.residual, enc.checksum, coder);
  if (!st.ok()) return st;
  out.shownChecksum = enc.checksum;
  out.frameBytes = writer->lastChunkBytes();
  if (truth && maxError >= 0) {
    ibr::Frame corrected = enc.finalImage;
    codec::Correction c = codec::MakeCorrection(&corrected, *truth, maxError);
    if (c.pixels > 0) {
      IBR_RETURN_IF_ERROR(writer->AddCorrection(index, c));
      out.correctionBytes = writer->lastChunkBytes();
      out.correctedPixels = c.pixels;
      out.correctionAlternativeBytes =
          c.alternativeBytes + (out.correctionBytes - c.mask.size() - c.values.size());
      out.shownChecksum = c.checksum;
    }
  }
  return out;
}

}  // namespace app
