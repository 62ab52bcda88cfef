// Live mode's worker thread: it encodes the newest pose asked for (app::LiveSession), so the GUI
// never waits on R_M or R_I; the GUI draws each frame when it is done, as ui::RemoteLink does for
// a server's frames. While the worker exists the session and its scene are the worker's: others
// reach the session only through With(), and destroy the worker (which waits for the frame under
// way) before they change the scene.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "app/pipeline/live_session.h"

namespace app {

class LiveWorker {
 public:
  // What a viewer shows of a finished frame, prepared on the worker.
  struct Shown {
    ibr::CameraPose pose;  // the pose asked for (the video coding's camera is its binary32 one)
    ibr::Frame final{ibr::Camera()};
    std::optional<ibr::Frame> reference;  // its I-frame, while the session keeps it
    ibr::Frame extracted{ibr::Camera()}, residual{ibr::Camera()};
    std::shared_ptr<const ibr::Frame> iframe;  // the frame itself with depth, when an I-frame
    uint32_t iframeId = 0;                     // and its id (codec::StreamDecoder::AddIFrame)
    double framesPerSecond = 0, residualPercent = 0;
    int iframes = 0;  // I-frames (the paper's coding) or anchors (the video coding)
    size_t count = 0;
    // The video coding: the frame's bytes as sent, and what the next pose's preview warps.
    std::optional<codec::VideoPreviewer> previewer;
    size_t bytes = 0;
    std::string error;  // the video coding failed (final is then empty)
  };
  // `done` runs on the worker after each pose it took (a GUI asks its own thread to draw).
  LiveWorker(LiveSession& session, ibr::Rgba8 background, std::function<void()> done);
  ~LiveWorker();  // waits for the frame under way
  LiveWorker(const LiveWorker&) = delete;
  LiveWorker& operator=(const LiveWorker&) = delete;

  // The newest pose wins: a pose not yet begun is replaced.
  void Request(const ibr::CameraPose& pose);
  // The newest finished frame not yet taken.
  std::optional<Shown> Take();
  // Nothing requested, under way or left to take.
  bool idle() const;
  // Runs `fn` on the session while no frame is being encoded.
  template <class F>
  auto With(F&& fn) const {
    std::lock_guard lock(sessionMutex_);
    return fn(static_cast<const LiveSession&>(*session_));
  }

 private:
  void Run();
  std::optional<Shown> ShowPaper(const ibr::CameraPose& pose);
  std::optional<Shown> ShowVideo(const ibr::CameraPose& pose);
  void Counters(Shown* shown) const;
  LiveSession* session_;
  ibr::Rgba8 background_;
  std::function<void()> done_;
  mutable std::mutex sessionMutex_;  // held by the worker while it encodes
  mutable std::mutex mutex_;         // the fields below
  std::condition_variable wake_;
  std::optional<ibr::CameraPose> pending_;
  std::optional<Shown> finished_;
  bool busy_ = false, stop_ = false;
  std::thread worker_;
};

}  // namespace app
