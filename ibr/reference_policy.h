// When the encoder renders a new I-frame (reference frame) instead of predicting.
#pragma once

namespace ibr {

struct ReferencePolicy {
  // A new I-frame at least every `iframeEvery` frames (1: every frame is an I-frame).
  int iframeEvery = 6;
  // ... or as soon as a predicted frame's residual exceeds this fraction of its pixels: that
  // frame is then rendered whole and becomes the new I-frame.
  double residualThreshold = 0.25;
  // How many I-frames the encoder and decoder keep (prediction uses the newest).
  int cachedIFrames = 4;
};

}  // namespace ibr
