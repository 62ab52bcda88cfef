// The video coding of a sequence (archive format v2, docs/format.md): every frame's colour is
// coded by AV1, and R_I's warp of the reference into the frame's camera is offered to the codec
// as one more reference beside its own previous frame; the codec's rate-distortion search picks
// per block. An anchor is a frame whose depth travels too (the I-frame role). With predicted
// references (the paper's P-frames, on by default) every decoded frame becomes the next
// reference, with the depth R_I rebuilt for it (interpolated at hits, the walk's hint at possible
// hits); else the newest anchor stays the reference. Closed loop: both sides warp *decoded*
// colour with decoded or rebuilt depth, and fill the possible hits the same way.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "codec/av1_coder.h"
#include "codec/camera_coder.h"
#include "codec/correction_coder.h"
#include "codec/entropy.h"
#include "codec/rate_control.h"
#include "ibr/encoder.h"
#include "ibr/frame.h"
#include "ibr/image_based_renderer.h"
#include "ibr/model_renderer.h"
#include "ibr/status.h"

namespace codec {

struct VideoSettings {
  Av1Settings av1;
  int anchorEvery = 6;  // a frame's depth is sent every this many frames
  bool warp = true;     // false: plain AV1 with the same reference structure (the ablation)
  int depthQuality = 48;  // AV1 quantizer of the anchors' depth (lossyDepth streams)
  // The warp (and the anchors' depth) only while the camera moves at least this much from one
  // frame to the next (CameraMotionDegrees); below it the codec's own motion search predicts
  // as well and the depth would be wasted (measured: docs/evaluation.md). 0: always.
  double warpMinDegrees = 6.0;
  // Rate control (`--bitrate`): when above 0, each frame's quantizer follows this budget of
  // bytes per frame (codec::RateController), starting from av1.quantizer. 0: av1.quantizer on
  // every frame.
  double targetBytesPerFrame = 0;
  // The codec's source picture. Empty: R_M's full render of every frame (the best quality).
  // Else the paper's final image under these settings (ibr::Encoder: R_I from its own exact
  // I-frames, R_M only for the possible hits and for its I-frames; an anchor is one of them, as
  // its depth must be exact), which keeps the paper's encode acceleration; the low-delay
  // encoder only.
  std::optional<ibr::EncoderSettings> finalImageSource;
  // The error-bounded mode (`--max-error E`, 0..64; -1 off): after AV1 every pixel further than
  // E from the source (R_M's full render) in any channel is corrected by the error-bounded
  // layer (codec/correction_coder.h, the archive's CORR chunk after the frame). Display only:
  // the references both sides keep are AV1's uncorrected frames. Not with a final-image source.
  int maxError = -1;
};

// How far the view moved between two cameras, in degrees: the turn of the view direction plus
// the eye's displacement as an angle seen from the look-at target. Encoder-side only (the
// decision travels as the frame's warped and anchor flags).
double CameraMotionDegrees(const ibr::Camera& from, const ibr::Camera& to);

// What both sides need to rebuild the frames (the archive's HEAD and VIDC chunks).
// VideoStreamInfo::backgroundFromColour's tolerance (levels of 255, every channel).
inline constexpr int kBackgroundTolerance = 4;

struct VideoStreamInfo {
  int width = 0, height = 0;
  ibr::Box3 bounds;
  ibr::PredictionSettings prediction;
  double depthQuantum = 0.5;  // of the anchors' depth, mm
  Av1Layout layout = Av1Layout::kYcocgR444x10;
  bool predictedReferences = true;  // every decoded frame predicts the next (else anchors only)
  // predictedReferences only: a possible hit whose decoded colour is the background's (within
  // kBackgroundTolerance on every channel) is background in the rebuilt depth, not its hint
  bool backgroundFromColour = false;
  bool lossyDepth = true;  // anchors' depth by AV1 (codec/depth_coder.h), else lossless planes
  bool leanFrames = false;  // the lean VFRM layout (VideoPayloadContext::lean)
  bool bareUnits = false;   // VIDC frame layout 2: units may be bare (VideoPayloadContext)
};

// One frame as stored (the VFRM chunk).
struct VideoFrame {
  uint32_t frameIndex = 0;
  ibr::Camera camera;
  bool key = false;     // an AV1 intra frame
  bool anchor = false;  // carries its depth: later frames warp from it
  bool warped = false;  // the codec was offered the warp of the newest anchor
  std::vector<uint8_t> unit;   // the AV1 temporal unit
  std::vector<uint8_t> depth;  // anchor only: EncodeLossyDepth, or EncodeDepthPlane with zstd
  uint32_t checksum = 0;       // FrameChecksum of the final image
};

// What a VFRM payload is coded against: the stream's frame layout (VIDC) and the frame before
// it in the stream. With `previous`, a frame other than a key frame codes its camera as the
// change from it (WritePoseChange or WriteCameraDelta); in the lean layout it also omits its
// frame index when that is previousIndex + 1, and its last length (docs/format.md). The parser
// must be given the same context.
struct VideoPayloadContext {
  bool lean = false;
  const ibr::Camera* previous = nullptr;
  uint32_t previousIndex = 0;
  // VIDC frame layout 2 (lean too): a unit is stored bare where it can be (codec/av1_unit.h,
  // flag bit 7); the parsed VideoFrame's unit is always the whole temporal unit. And given the
  // two frames before `previous` (newest first), a pose change may be predicted
  // (WritePoseChange).
  bool bareUnits = false;
  PoseHistory earlier{};
};
std::vector<uint8_t> EncodeVideoPayload(const VideoFrame& frame,
                                        const VideoPayloadContext& context = {});
ibr::StatusOr<VideoFrame> ParseVideoPayload(std::span<const uint8_t> payload, int width, int height,
                                            const VideoPayloadContext& context = {});

// The warp both sides compute: R_I from `reference` into `camera`. Definite hits and misses as
// R_I gives them; a possible hit takes the reference's pixel where the walk's hint projects, or
// else `previous` (RGB, the last decoded frame) at the same pixel. `depth` is what the frame's
// own depth is rebuilt from: R_I's at hits, the hint at possible hits, background elsewhere.
struct Warp {
  std::vector<uint8_t> rgb;
  std::vector<float> depth;
  std::vector<uint32_t> possibleAt;  // the possible hits' pixel indices, in order
};
Warp WarpPicture(const ibr::Frame& reference, const ibr::Camera& camera,
                 std::span<const uint8_t> previous, const ibr::Box3& bounds,
                 const ibr::PredictionSettings& prediction);

// The state both sides keep between frames: the reference and the previous final image.
class VideoState {
 public:
  explicit VideoState(const VideoStreamInfo& info) : info_(info) {}
  const VideoStreamInfo& info() const { return info_; }
  bool hasReference() const { return reference_ != nullptr; }
  const std::shared_ptr<const ibr::Frame>& reference() const { return reference_; }
  const std::vector<uint8_t>& previous() const { return previous_; }  // the last final image, RGB
  // The warp of the reference into `camera` (empty before the first anchor).
  Warp Predict(const ibr::Camera& camera) const;
  // The warp `frame` needs: for the codec when it is warped, or for its rebuilt depth when that
  // becomes the next reference (not an anchor, predicted references on); else empty. Both sides
  // decide alike from the frame's flags.
  Warp PredictFor(const VideoFrame& frame) const {
    const bool needed = frame.warped || (!frame.anchor && info_.predictedReferences);
    return needed ? Predict(frame.camera) : Warp{};
  }
  // Whether the next frame can be offered the warp.
  bool CanOffer(bool key) const { return hasReference() && !key && WarpAllowed(sinceKey_ + 1); }
  // After a frame: its final image (RGB), the warp PredictFor gave it (empty before the first
  // anchor: the frame's depth is rebuilt from it) and, for an anchor, its coded depth (in
  // `frame`).
  ibr::Status Advance(const VideoFrame& frame, std::vector<uint8_t> finalRgb, Warp predicted);

 private:
  VideoStreamInfo info_;
  std::shared_ptr<const ibr::Frame> reference_;
  std::vector<uint8_t> previous_;
  uint32_t sinceKey_ = 0;
  std::unique_ptr<Av1PlaneDecoder> depthDecoder_;  // lossy depth: the anchors' depth stream
};

// Encoder side: R_M renders each frame whole (the codec's source), AV1 codes it with the warp.
struct EncodedVideoFrame {
  VideoFrame frame;       // its checksum: of AV1's frame, before any correction
  ibr::Frame finalImage;  // what every decoder shows (alpha 255; corrected, with maxError)
  ibr::Frame render;      // the codec's source (R_M's full render, or the paper's final image)
  std::optional<Correction> correction;  // VideoSettings::maxError: the error-bounded layer
  uint64_t possibleHits = 0;
  double renderMs = 0, warpMs = 0, codeMs = 0;
};

class VideoEncoder {
 public:
  static ibr::StatusOr<std::unique_ptr<VideoEncoder>> Create(const ibr::ModelRenderer& renderer,
                                                             const VideoStreamInfo& info,
                                                             const VideoSettings& settings);
  ibr::StatusOr<EncodedVideoFrame> Encode(const ibr::Camera& camera);
  // The next frame is an anchor (a client asked for a fresh reference).
  void ForceAnchor() { forceAnchor_ = true; }
  const VideoStreamInfo& info() const { return state_.info(); }

 private:
  VideoEncoder(const ibr::ModelRenderer& r, const VideoStreamInfo& i, const VideoSettings& s)
      : renderer_(r), settings_(s), state_(i) {}
  const ibr::ModelRenderer& renderer_;
  VideoSettings settings_;
  VideoState state_;
  std::unique_ptr<Av1Encoder> av1_;
  std::unique_ptr<Av1PlaneEncoder> depth_;
  std::optional<RateController> rate_;
  uint32_t nextIndex_ = 0, sinceAnchor_ = 0;
  bool forceAnchor_ = false;
  std::optional<ibr::Camera> previousCamera_;
  std::unique_ptr<ibr::Encoder> source_;  // VideoSettings::finalImageSource
  ibr::Frame Source(const ibr::Camera& camera, bool anchor);
};

// What a client's preview needs, copied out of a decoder: the reference (shared) and the last
// decoded frame, so a preview can be made on one thread while the decoder goes on on another.
class VideoPreviewer {
 public:
  VideoPreviewer(const VideoStreamInfo& info, std::shared_ptr<const ibr::Frame> reference,
                 std::vector<uint8_t> previous)
      : info_(info), reference_(std::move(reference)), previous_(std::move(previous)) {}
  // The warp of the reference into `camera`; with `step` above 1 a coarse pass (every step-th
  // pixel each way, enlarged: codec::PreviewStep); kNotFound before the first anchor.
  ibr::StatusOr<ibr::Frame> Preview(const ibr::Camera& camera, int step = 1) const;

 private:
  VideoStreamInfo info_;
  std::shared_ptr<const ibr::Frame> reference_;
  std::vector<uint8_t> previous_;
};

// Decoder side: frames in order from a key frame (kInvalidArgument otherwise; Reset to seek).
class VideoDecoder {
 public:
  static ibr::StatusOr<std::unique_ptr<VideoDecoder>> Create(const VideoStreamInfo& info);
  ibr::StatusOr<ibr::Frame> Decode(const VideoFrame& frame);
  // What a client can show at once for a new camera: the warp of the current reference (the
  // last decoded frame with its rebuilt depth); kNotFound before the first anchor.
  // With `step` above 1 a coarse pass (every step-th pixel each way, enlarged).
  ibr::StatusOr<ibr::Frame> Preview(const ibr::Camera& camera, int step = 1) const;
  VideoPreviewer Previewer() const;  // the same, copied out to keep beside the decoder
  // Whether `frame` can be decoded next without a Reset.
  bool Continues(const VideoFrame& frame) const;
  ibr::Status Reset();

 private:
  explicit VideoDecoder(const VideoStreamInfo& info) : state_(info) {}
  VideoState state_;
  std::unique_ptr<Av1Decoder> av1_;
  bool started_ = false;
  uint32_t next_ = 0;
};

// The final image from RGB bytes (alpha 255), as both sides build it.
ibr::Frame FrameFromRgb(const ibr::Camera& camera, std::span<const uint8_t> rgb);
// The same colour without depth (ibr::Frame::ColourOnly): the frame VideoDecoder shows.
ibr::Frame ColourFrameFromRgb(const ibr::Camera& camera, std::span<const uint8_t> rgb);

}  // namespace codec
