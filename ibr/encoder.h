// The encoder (server side): R_I predicts from the newest I-frame, R_M renders the possible-hit
// pixels through its pixel-list path, and the residual is their colours in scanline order.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "ibr/iframe_cache.h"
#include "ibr/image_based_renderer.h"
#include "ibr/model_renderer.h"
#include "ibr/reference_policy.h"
#include "ibr/references.h"

namespace ibr {

enum class FrameType : uint8_t { kIFrame = 0, kPredicted = 1 };

struct EncoderSettings {
  PredictionSettings prediction;
  ReferencePolicy policy;
  // Start R_M's search for a possible-hit pixel at the walk's hint minus this margin (mm);
  // negative: exact path, search from the near end (bit-identical to a full render).
  double hintMargin = -1.0;
  // I-frame depth quantum, mm (ibr::IsValidDepthQuantum); the stream's header carries it.
  double depthQuantum = kDefaultDepthQuantum;
  // Applied to every I-frame after ibr::NormalizeIFrame, before it predicts: a lossy I-frame
  // coder's round trip (codec::QuantizeColor), so encoder and decoder predict from the same
  // decoded I-frame. Empty: lossless.
  std::function<void(Frame*)> transformIFrame;
};

// What the encoder produced for one frame. For an I-frame, `iframe` holds the full R_M render
// and `residual` is empty; for a predicted frame, `residual` holds 3 bytes (RGB) per possible
// hit pixel in scanline order: no addresses.
struct EncodedFrame {
  EncodedFrame(const Camera& c, Frame f) : camera(c), finalImage(std::move(f)) {}
  FrameType type = FrameType::kIFrame;
  uint32_t referenceId = 0;  // the I-frame predicted from (an I-frame's own id)
  std::optional<uint32_t> secondReferenceId;  // a predicted frame's second reference, if any
  References references() const { return {referenceId, secondReferenceId}; }
  Camera camera;
  std::shared_ptr<const Frame> iframe;
  std::vector<uint8_t> residual;
  uint32_t checksum = 0;  // FrameChecksum of the final image
  Frame finalImage;
  std::vector<PixelClass> classes;     // empty for an I-frame
  std::vector<PossibleHitRule> rules;  // why, for each possible hit (empty for an I-frame)
  std::vector<uint32_t> order;         // the possible-hit pixels in scanline order
  uint64_t residualPixels = 0;
  uint64_t classPixels[3] = {0, 0, 0};  // R_I's counters by PixelClass (predicted frames)
  uint64_t possibleByRule[static_cast<int>(PossibleHitRule::kCount)] = {};  // and their rules
  uint64_t walkSteps = 0;
  double predictMs = 0, residualMs = 0, totalMs = 0;
};

class Encoder {
 public:
  Encoder(const ModelRenderer& renderer, const Box3& bounds, const EncoderSettings& settings);
  // Encodes the next frame of a sequence, choosing I-frame or prediction by the policy.
  EncodedFrame Encode(const Camera& camera);
  // Encodes predicted from the newest I-frame regardless of the policy (an I-frame when there
  // is none yet).
  EncodedFrame EncodePredicted(const Camera& camera);
  // Encodes predicted from these cached I-frames (ibr/references.h; each must be cached:
  // EncodeIFrame's ids, at most policy.cachedIFrames back).
  EncodedFrame EncodePredicted(const Camera& camera, const References& references);
  EncodedFrame EncodeIFrame(const Camera& camera);
  // The I-frame of `camera` as EncodeIFrame makes it (rendered, normalized, transformed), not
  // added: for a planner that tries I-frames before it chooses one (ibr/span_planner.h).
  std::shared_ptr<Frame> RenderIFrame(const Camera& camera) const;
  // Adds an I-frame that RenderIFrame made, here or on an encoder with the same settings.
  EncodedFrame AddIFrame(std::shared_ptr<const Frame> iframe);
  const EncoderSettings& settings() const { return settings_; }
  const ModelRenderer& renderer() const { return renderer_; }
  const Box3& bounds() const { return bounds_; }

 private:
  const ModelRenderer& renderer_;
  Box3 bounds_;
  EncoderSettings settings_;
  IFrameCache cache_;
  uint32_t nextId_ = 0;
  int sinceIFrame_ = 0;
  double residualSinceIFrame_ = 0;              // residual pixels of the predicted frames since it
  uint64_t lastResidual_ = 0, lastPixels_ = 0;  // of the last predicted frame, of the frame size
  bool CycleEnds() const;                       // Encode's decision: this frame becomes an I-frame
};

}  // namespace ibr
