// The live session of a local volume: each new pose the user drags to is encoded at once (R_I
// from the newest I-frame, R_M's residual rays, a new I-frame when the policy asks), the
// interaction recorded as a camera path, and what the views show (the final image, its I-frame,
// the counters) kept. No Qt: the GUI drives it from its worker thread and draws what it returns;
// a test drives it directly.
#pragma once

#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "app/pipeline/scene_setup.h"
#include "ibr/encoder.h"
#include "ibr/stopwatch.h"

namespace app {

class LiveSession {
 public:
  // `scene` must outlive the session (or until Restart names another); its R_M and encoder
  // settings are used as they are.
  explicit LiveSession(Scene& scene) : scene_(&scene) {}

  // The frame of `pose`, encoded; nullptr when `pose` is the pose shown last (a redraw) or gives
  // no valid camera. The pointer stays valid until the next call.
  const ibr::EncodedFrame* Show(const ibr::CameraPose& pose);
  // A fresh encoder for `scene` (the same or another): the next frame is an I-frame. The
  // recording is kept.
  void Restart(Scene& scene);

  // The I-frame a shown frame was predicted from (or is), while it is among the newest 8.
  std::shared_ptr<const ibr::Frame> Reference(uint32_t id) const;
  const std::vector<ibr::CameraPose>& recorded() const { return recorded_; }
  // The newest kKeptFrames encoded frames (for tests and decoding checks).
  const std::vector<ibr::EncodedFrame>& frames() const { return frames_; }
  static constexpr size_t kKeptFrames = 32;
  static constexpr size_t kKeptReferences = 8;

  size_t count() const { return count_; }  // frames encoded since the session began
  int iframes() const { return iframes_; }
  double framesPerSecond() const { return fps_; }
  double residualPercent() const { return residual_; }  // of the newest frame's pixels

 private:
  Scene* scene_;
  std::unique_ptr<ibr::Encoder> encoder_;
  std::vector<ibr::EncodedFrame> frames_;
  std::vector<ibr::CameraPose> recorded_;
  std::optional<ibr::CameraPose> last_;
  std::map<uint32_t, std::shared_ptr<const ibr::Frame>> references_;
  std::optional<ibr::Clock::time_point> lastTime_;
  size_t count_ = 0;
  int iframes_ = 0;
  double fps_ = 0, residual_ = 0;
};

}  // namespace app
