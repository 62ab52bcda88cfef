#include "app/pipeline/archive_export.h"

namespace app {

ibr::StatusOr<ExportedFrame> WriteFrame(codec::ArchiveWriter* writer, uint32_t index,
                                        const ibr::EncodedFrame& enc, int iframeStep,
                                        codec::PlaneCoding planeCoding, const ibr::Frame* truth,
                                        int maxError, codec::ResidualCoder coder) {
  ExportedFrame out;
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
