// Encoder side of the video coding when the whole path is known and no frame takes the warp (an
// archive of a slow orbit or a zoom): libaom's look-ahead coding (Av1LookaheadEncoder), frames
// out in order some frames late. The frames are ordinary VFRM frames without warp or depth:
// VideoDecoder reads them unchanged. Measured against the low-delay coding: docs/evaluation.md.
#pragma once

#include <deque>
#include <memory>
#include <vector>

#include "codec/av1_coder.h"
#include "codec/warp_video.h"
#include "ibr/model_renderer.h"

namespace codec {

class LookaheadVideoEncoder {
 public:
  static ibr::StatusOr<std::unique_ptr<LookaheadVideoEncoder>> Create(
      const ibr::ModelRenderer& renderer, const VideoStreamInfo& info,
      const VideoSettings& settings, int lookahead);
  // Renders the next frame and hands it to the codec; returns the frames that came out.
  ibr::StatusOr<std::vector<EncodedVideoFrame>> Encode(const ibr::Camera& camera);
  // After the last camera: the frames still held back.
  ibr::StatusOr<std::vector<EncodedVideoFrame>> Finish();

 private:
  LookaheadVideoEncoder(const ibr::ModelRenderer& r, const VideoStreamInfo& i)
      : renderer_(r), info_(i) {}
  // The frames of `units`, oldest pending cameras first, each decoded as a decoder will.
  ibr::StatusOr<std::vector<EncodedVideoFrame>> Emit(std::vector<std::vector<uint8_t>> units,
                                                     double codeMs);
  struct Pending {
    ibr::Camera camera;
    ibr::Frame render;
    double renderMs = 0;
  };
  const ibr::ModelRenderer& renderer_;
  VideoStreamInfo info_;
  std::unique_ptr<Av1LookaheadEncoder> av1_;
  std::unique_ptr<Av1Decoder> decoder_;  // the final images (and checksums) as every decoder shows them
  std::deque<Pending> pending_;
  uint32_t nextIndex_ = 0;
};

}  // namespace codec
