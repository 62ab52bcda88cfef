// When the encoder renders a new I-frame (reference frame) instead of predicting, and which
// cached I-frames a predicted frame uses.
#pragma once

#include <cstdint>

namespace ibr {

// kNewest: the newest I-frame (a live session, where the next pose is not known). kBoth: where
// the path is known (archive export, ibr::PathEncoder), a frame between two I-frames is
// predicted from both (ibr/references.h), the nearer in the path first; the I-frame after it is
// encoded before it, so encoding order differs from display order.
enum class ReferenceChoice : uint8_t { kNewest = 0, kBoth = 1 };

// kFixed: a new I-frame every `iframeEvery` frames (or past the residual threshold). kCost (a
// live session's causal schedule, ReferenceChoice::kNewest only): a new I-frame as soon as the
// last predicted frame's residual cost more than the average cost per frame of the I-frame's
// cycle so far, the I-frame counted as `iframeCost` residual pixels per pixel (the rule that
// minimizes the average when the residual grows with the distance to the reference); the
// residual threshold still applies and `iframeEvery` becomes the longest cycle. kPlanned (a known
// path with ReferenceChoice::kBoth: archive export, ibr/span_planner.h): each span between two
// I-frames as long as its every frame, predicted from both, keeps `minPsnr` against its full
// render; `iframeEvery` the longest span.
enum class Schedule : uint8_t { kFixed = 0, kCost = 1, kPlanned = 2 };

struct ReferencePolicy {
  // A new I-frame at least every `iframeEvery` frames (1: every frame is an I-frame).
  int iframeEvery = 6;
  // ... or as soon as a predicted frame's residual exceeds this fraction of its pixels: that
  // frame is then rendered whole and becomes the new I-frame.
  double residualThreshold = 0.25;
  // How many I-frames the encoder and decoder keep (kBoth needs 2).
  int cachedIFrames = 4;
  ReferenceChoice references = ReferenceChoice::kBoth;
  Schedule schedule = Schedule::kFixed;
  // What an I-frame costs in residual pixels, per pixel of the frame: a lossless I-frame of the
  // ch2 orbit at 512x512 takes about 5.8 bits a pixel, a residual pixel about 7.6 bits
  // (docs/evaluation.md), so 0.75.
  double iframeCost = 0.75;
  // kPlanned: the PSNR (dB) every predicted frame must keep against its full render.
  double minPsnr = 40;
};

}  // namespace ibr
