#include "codec/archive_decoder.h"

#include "codec/residual_coder.h"

namespace codec {

using ibr::Status;
using ibr::StatusCode;

ArchiveDecoder::ArchiveDecoder(const ArchiveReader& reader)
    : reader_(reader),
      decoder_(reader.header().bounds, reader.header().Prediction(),
               static_cast<int>(reader.header().cachedIFrames)) {}

ibr::StatusOr<ibr::Frame> ArchiveDecoder::DecodeFrame(size_t k, ibr::ExtractedImage* extracted) {
  if (k >= reader_.frameCount()) return Status(StatusCode::kInvalidArgument, "no such frame");
  const StoredFrame& f = reader_.frame(k);
  if (f.type == ChunkFrameType::kIFrame) {
    auto frame = reader_.DecodeIFrame(k);
    if (!frame.ok()) return frame.status();
    if (!decoder_.HasIFrame(f.id)) decoder_.AddIFrame(f.id, std::make_shared<ibr::Frame>(*frame));
    return frame;
  }
  if (!decoder_.HasIFrame(f.id)) {
    int ik = reader_.FindIFrame(f.id);
    if (ik < 0)
      return Status(StatusCode::kNotFound, "frame " + std::to_string(f.frameIndex) +
                                               ": its I-frame " + std::to_string(f.id) +
                                               " is not in the archive");
    auto iframe = reader_.DecodeIFrame(static_cast<size_t>(ik));
    if (!iframe.ok()) return iframe.status();
    decoder_.AddIFrame(f.id, std::make_shared<ibr::Frame>(std::move(iframe).value()));
  }
  auto prediction = decoder_.Predict(f.id, f.camera);
  if (!prediction.ok()) return prediction.status();
  if (prediction->order.size() != f.residualPixels)
    return Status(StatusCode::kCorrupt,
                  "frame " + std::to_string(f.frameIndex) + ": the archive holds " +
                      std::to_string(f.residualPixels) + " residual pixels, R_I finds " +
                      std::to_string(prediction->order.size()));
  std::vector<uint8_t> samples;
  IBR_RETURN_IF_ERROR(DecodeResidual(f.residual, f.residualCoder, prediction->extracted.frame,
                                     prediction->order, &samples));
  if (extracted) *extracted = prediction->extracted;
  auto final = decoder_.Compose(std::move(prediction).value(), samples, f.checksum);
  if (final.ok() && f.corrected) IBR_RETURN_IF_ERROR(ApplyCorrection(f.correction, &*final));
  return final;
}

}  // namespace codec
