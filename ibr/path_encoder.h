// Encoding a known path (archive export, simulate, compare): the frames come out in encoding
// order, each with its position in the path. With ReferenceChoice::kNewest it is Encoder::Encode
// frame after frame. With kBoth, I-frames stand every `iframeEvery` frames of the path; each is
// encoded before the frames between it and the previous one, which are predicted from both
// (the nearer first, the earlier on a tie). A predicted frame whose residual exceeds the
// policy's threshold becomes an I-frame as in Encoder::Encode, and the frames after it in the
// span use it in place of the earlier I-frame (and only it once the cache has dropped the
// closing one). Frames after the last I-frame of the path have only the one before them. With
// Schedule::kPlanned, ibr::SpanPlanner chooses each span's length instead (its planning time is
// counted in the closing I-frame's totalMs).
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "ibr/encoder.h"
#include "ibr/span_planner.h"

namespace ibr {

struct PathFrame {
  uint32_t index;  // position in the path (display order)
  EncodedFrame frame;
};

class PathEncoder {
 public:
  // `encoder` must outlive this; its policy decides.
  PathEncoder(Encoder& encoder, std::vector<Camera> cameras);
  // The next frame in encoding order; nullopt after the last.
  std::optional<PathFrame> Next();

 private:
  struct Anchor {
    uint32_t index, id;
    std::shared_ptr<const Frame> frame;
  };
  bool PlanSpan();
  PathFrame EncodeInSpan(uint32_t index);
  Encoder& encoder_;
  std::vector<Camera> cameras_;
  bool both_;
  uint32_t next_ = 0;                // kNewest: the next frame
  std::deque<uint32_t> queue_;       // kBoth: the span's frames in encoding order
  uint32_t spanEnd_ = 0;             // the span's last frame
  std::optional<uint32_t> closing_;  // the span's closing I-frame, if it has one
  std::optional<Anchor> before_, after_;
  int addedAfterClosing_ = 0;  // I-frames encoded since after_ (the cache drops the oldest)
  std::unique_ptr<SpanPlanner> planner_;  // Schedule::kPlanned
  double planMs_ = 0;                     // planning of the span not yet charged to a frame
};

}  // namespace ibr
