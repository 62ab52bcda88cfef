#include "codec/archive_decoder.h"

#include "codec/residual_coder.h"
#include "ibr/image_metrics.h"

namespace codec {

using ibr::Status;
using ibr::StatusCode;

StreamDecoder::StreamDecoder(const ArchiveHeader& h)
    : decoder_(h.bounds, h.Prediction(), static_cast<int>(h.cachedIFrames)),
      width_(h.width),
      height_(h.height),
      depthQuantum_(h.depthQuantum) {
  if (h.coding == Coding::kVideo) {
    auto v = VideoDecoder::Create(h.Video());
    if (v.ok()) video_ = std::move(v).value();
  }
}

bool StreamDecoder::VideoContinues(const StoredFrame& f) const {
  return video_ && video_->Continues(f.video);
}

Status StreamDecoder::SeekVideo() {
  if (!video_) return Status(StatusCode::kInternal, "AV1 decoder unavailable");
  return video_->Reset();
}

void StreamDecoder::AddIFrame(uint32_t id, const ibr::Frame& iframe) {
  decoder_.AddIFrame(id, std::make_shared<ibr::Frame>(iframe));
  haveIFrame_ = true;
  newestIFrame_ = id;
}

int PreviewStep(int width, int height) {
  const double pixels = static_cast<double>(width) * height;
  int step = 1;
  while (pixels / (static_cast<double>(step) * step) > 200000 && step < 8) ++step;
  return step;
}

ibr::StatusOr<ibr::Frame> StreamDecoder::Preview(const ibr::Camera& camera, int step) const {
  if (video_) return video_->Preview(camera, step);
  if (step > 1)
    return ibr::CoarsePreview(camera, step, [this](const ibr::Camera& c) { return Preview(c, 1); });
  if (!haveIFrame_) return Status(StatusCode::kNotFound, "no I-frame received yet");
  auto p = decoder_.PredictAnySize(newestIFrame_, camera);
  if (!p.ok()) return p.status();
  return ibr::FillPossibleHits(p->extracted, decoder_.FindIFrame(newestIFrame_),
                               shown_ ? &*shown_ : nullptr);
}

ibr::StatusOr<ibr::Frame> StreamDecoder::Decode(const StoredFrame& f,
                                                ibr::ExtractedImage* extracted) {
  if (f.camera.width() != width_ || f.camera.height() != height_)
    return Status(StatusCode::kCorrupt, "frame size differs from the header's");
  if (f.type == ChunkFrameType::kVideo) {
    if (!video_) return Status(StatusCode::kInternal, "AV1 decoder unavailable");
    auto frame = video_->Decode(f.video);
    // The error-bounded layer changes what is shown, not what the next frame predicts from.
    if (frame.ok() && f.corrected) IBR_RETURN_IF_ERROR(ApplyCorrection(f.correction, &*frame));
    return frame;
  }
  if (f.type == ChunkFrameType::kIFrame) {
    auto frame = DecodeIFramePlanes(f, depthQuantum_);
    if (!frame.ok()) return frame.status();
    // Prediction uses the I-frame as coded; a correction only changes what is shown.
    if (!decoder_.HasIFrame(f.id)) AddIFrame(f.id, *frame);
    if (f.corrected) IBR_RETURN_IF_ERROR(ApplyCorrection(f.correction, &*frame));
    return frame;
  }
  auto prediction = decoder_.Predict(f.references(), f.camera);
  if (!prediction.ok())
    return Status(prediction.status().code(),
                  "frame " + std::to_string(f.frameIndex) + ": " + prediction.status().message());
  if (prediction->order.size() != f.residualPixels)
    return Status(StatusCode::kCorrupt,
                  "frame " + std::to_string(f.frameIndex) + ": the stream holds " +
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

ArchiveDecoder::ArchiveDecoder(const ArchiveReader& reader)
    : reader_(reader), stream_(reader.header()) {}

ibr::StatusOr<ibr::Frame> ArchiveDecoder::DecodeFrame(size_t k, ibr::ExtractedImage* extracted) {
  if (k >= reader_.frameCount()) return Status(StatusCode::kInvalidArgument, "no such frame");
  const StoredFrame& f = reader_.frame(k);
  if (f.type == ChunkFrameType::kVideo) return DecodeVideoFrame(k);
  // Random access: a predicted frame's I-frames are decoded from the archive when not cached.
  if (f.type == ChunkFrameType::kPredicted)
    for (int r = 0; r < f.references().count(); ++r)
      IBR_RETURN_IF_ERROR(CacheIFrame(f.frameIndex, f.references()[r]));
  return stream_.Decode(f, extracted);
}

ibr::Status ArchiveDecoder::CacheIFrame(uint32_t frameIndex, uint32_t id) {
  if (stream_.HasIFrame(id)) return Status::Ok();
  const int k = reader_.FindIFrame(id);
  if (k < 0)
    return Status(StatusCode::kNotFound, "frame " + std::to_string(frameIndex) + ": its I-frame " +
                                             std::to_string(id) + " is not in the archive");
  auto iframe = reader_.DecodeIFrame(static_cast<size_t>(k));
  if (!iframe.ok()) return iframe.status();
  stream_.AddIFrame(id, *iframe);
  return Status::Ok();
}

// A video frame depends on every frame since its key frame: decode on from the last one
// decoded when k follows it, else from the newest key frame at or before k.
ibr::StatusOr<ibr::Frame> ArchiveDecoder::DecodeVideoFrame(size_t k) {
  if (!stream_.VideoContinues(reader_.frame(k))) {
    size_t key = k;
    while (key > 0 && !reader_.frame(key).video.key) --key;
    if (!reader_.frame(key).video.key)
      return Status(StatusCode::kCorrupt, "no key frame before frame " + std::to_string(k));
    IBR_RETURN_IF_ERROR(stream_.SeekVideo());
    for (size_t j = key; j < k; ++j) {
      auto skipped = stream_.Decode(reader_.frame(j));
      if (!skipped.ok()) return skipped.status();
    }
  }
  return stream_.Decode(reader_.frame(k));
}

}  // namespace codec
