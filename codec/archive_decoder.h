// The client side of an archive: decodes any frame from its I-frame and its residual alone,
// with R_I and no volume, and checks each final image's checksum.
#pragma once

#include <map>
#include <memory>
#include <optional>

#include "codec/archive.h"
#include "ibr/decoder.h"

namespace codec {

// Decodes frames in the order they arrive (a network stream, or an archive in file order): an
// I-frame is kept for the frames that follow; a predicted frame needs its I-frames received
// before it (kNotFound).
class StreamDecoder {
 public:
  explicit StreamDecoder(const ArchiveHeader& header);
  ibr::StatusOr<ibr::Frame> Decode(const StoredFrame& frame,
                                   ibr::ExtractedImage* extracted = nullptr);
  bool HasIFrame(uint32_t id) const { return decoder_.HasIFrame(id); }
  // Keeps an I-frame decoded elsewhere (random access into an archive).
  void AddIFrame(uint32_t id, const ibr::Frame& iframe);
  // What a client can show at once for a new camera, before the server's residual arrives: R_I
  // from the newest I-frame, each possible-hit pixel filled from the I-frame where the walk's
  // hint projects, else from the frame shown now at the same place (SetShown;
  // ibr::FillPossibleHits). kNotFound before the first I-frame. With `step` > 1 it is a coarse pass
  // (ibr::CoarsePose): R_I on 1/step^2 of the pixels, enlarged (a preview while the camera moves;
  // the exact frame follows).
  ibr::StatusOr<ibr::Frame> Preview(const ibr::Camera& camera, int step = 1) const;
  // The frame the client shows now (the last exact one), which a preview's possible hits fall
  // back to. Only a client that previews keeps it: decoding alone copies nothing.
  void SetShown(const ibr::Frame& frame) { shown_ = frame; }
  // Video coding: whether `frame` follows the last one decoded (else SeekVideo first).
  bool VideoContinues(const StoredFrame& frame) const;
  // Video coding: starts again, so that the next frame decoded must be a key frame.
  ibr::Status SeekVideo();

 private:
  ibr::Decoder decoder_;
  std::unique_ptr<VideoDecoder> video_;
  std::optional<ibr::Frame> shown_;  // SetShown's
  int width_, height_;
  double depthQuantum_;
  bool haveIFrame_ = false;
  uint32_t newestIFrame_ = 0;
};

// The coarse step a client's preview of a width x height frame uses: 1 (every pixel) up to
// 200,000 pixels, where R_I on every pixel takes about 13 ms on 2 cores (384x384); then the
// smallest step that keeps R_I to about that many pixels (2 at 512x512: 3.4x faster, 0.5 dB
// lower; bench/preview_speed).
int PreviewStep(int width, int height);

class ArchiveDecoder {
 public:
  explicit ArchiveDecoder(const ArchiveReader& reader);
  // Frame k (display order)'s final image. Fails kNotFound when an I-frame it needs is missing from
  // the archive, kCorrupt when a stream is damaged or the checksum differs.
  ibr::StatusOr<ibr::Frame> DecodeFrame(size_t k, ibr::ExtractedImage* extracted = nullptr);

 private:
  ibr::StatusOr<ibr::Frame> DecodeVideoFrame(size_t k);
  ibr::Status CacheIFrame(uint32_t frameIndex, uint32_t id);  // decodes it unless cached
  const ArchiveReader& reader_;
  StreamDecoder stream_;
};

}  // namespace codec
