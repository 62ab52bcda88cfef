// The GUI's connection to `ibrac serve`: a worker thread sends the newest pose and receives its
// exact frame, so the window never waits on the network; the window shows the preview of a new
// pose at once (from the cached I-frame) and the exact frame when it arrives.
#pragma once

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "app/remote/remote_client.h"

namespace ui {

class RemoteLink {
 public:
  // `arrived` runs on the worker thread, once per frame (or once with the error that ended it).
  using Arrived = std::function<void(ibr::StatusOr<app::RemoteSession::Received>)>;
  RemoteLink(std::unique_ptr<app::RemoteSession> session, Arrived arrived);
  ~RemoteLink();
  // The newest pose wins: a pose not yet sent is replaced.
  void Request(const ibr::CameraPose& pose);
  ibr::StatusOr<ibr::Frame> Preview(const ibr::Camera& camera, int step = 1) const {
    return session_->Preview(camera, step);
  }
  const app::RemoteSession& session() const { return *session_; }

 private:
  void Run();
  std::unique_ptr<app::RemoteSession> session_;
  Arrived arrived_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::optional<ibr::CameraPose> pending_;
  bool stop_ = false;
  std::thread worker_;
};

}  // namespace ui
