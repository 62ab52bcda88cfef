// The live session of a local volume: each new pose the user drags to is encoded at once (R_I
// from the newest I-frame, R_M's residual rays, a new I-frame when the policy asks), the
// interaction recorded as a camera path, and what the views show (the final image, its I-frame,
// the counters) kept. No Qt: the GUI drives it from its worker thread and draws what it returns;
// a test drives it directly. Two codings: the paper's (exact: Show) or, given VideoOptions, the
// video coding as `ibrac serve --coding video` streams it (ShowVideo), each frame decoded at once
// by a client's decoder kept here, as a remote viewer would see it.
#pragma once

#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "app/pipeline/scene_setup.h"
#include "app/pipeline/video_encode.h"
#include "codec/archive.h"
#include "codec/warp_video.h"
#include "ibr/encoder.h"
#include "ibr/stopwatch.h"

namespace app {

class LiveSession {
 public:
  // `scene` must outlive the session (or until Restart names another); its R_M and encoder
  // settings are used as they are.
  explicit LiveSession(Scene& scene, std::optional<VideoOptions> video = std::nullopt)
      : scene_(&scene), video_(std::move(video)) {}
  bool video() const { return video_.has_value(); }

  // The frame of `pose`, encoded; nullptr when `pose` is the pose shown last (a redraw) or gives
  // no valid camera, or in the video coding. The pointer stays valid until the next call.
  const ibr::EncodedFrame* Show(const ibr::CameraPose& pose);
  // The video coding's frame of `pose` (nullptr as Show, or in the paper's coding), and what the
  // client's decoder made of it: `decoded` (bit for bit the encoder's final image, else an
  // error) and its preview state for the next pose.
  struct VideoShown {
    codec::EncodedVideoFrame encoded;
    size_t bytes = 0;  // the frame's payload as a server sends it
    codec::VideoPreviewer previewer;
  };
  ibr::StatusOr<const VideoShown*> ShowVideo(const ibr::CameraPose& pose);
  const VideoShown* lastVideo() const { return videoShown_ ? &*videoShown_ : nullptr; }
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
  // Counts the frame shown (for either coding).
  void Count(const ibr::CameraPose& pose, double residualPixels, const ibr::Camera& camera);
  ibr::Status StartVideo(const ibr::Camera& camera);
  Scene* scene_;
  std::optional<VideoOptions> video_;
  std::unique_ptr<ibr::Encoder> encoder_;
  std::unique_ptr<codec::VideoEncoder> videoEncoder_;
  std::unique_ptr<codec::VideoDecoder> videoDecoder_;
  std::optional<VideoShown> videoShown_;
  codec::ArchiveHeader videoHeader_;  // the stream's, as a server's WELC carries it
  // The cameras of the three frames before (newest first) and the index of the last: what the
  // next payload is coded against.
  std::optional<ibr::Camera> videoCameras_[3];
  uint32_t videoLastIndex_ = 0;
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
