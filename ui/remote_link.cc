#include "ui/remote_link.h"

namespace ui {

RemoteLink::RemoteLink(std::unique_ptr<app::RemoteSession> session, Arrived arrived)
    : session_(std::move(session)), arrived_(std::move(arrived)), worker_([this] { Run(); }) {}

RemoteLink::~RemoteLink() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  session_->Abort();  // a receive in progress returns at once
  worker_.join();
}

void RemoteLink::Request(const ibr::CameraPose& pose) {
  {
    std::lock_guard lock(mutex_);
    pending_ = pose;
  }
  wake_.notify_one();
}

void RemoteLink::Run() {
  while (true) {
    ibr::CameraPose pose;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || pending_; });
      if (stop_) return;
      pose = *pending_;
      pending_.reset();
    }
    if (auto s = session_->SendPose(pose); !s.ok()) {
      arrived_(s);
      return;
    }
    auto got = session_->ReceiveFrame();
    {
      std::lock_guard lock(mutex_);
      if (stop_) return;
    }
    const bool failed = !got.ok();
    arrived_(std::move(got));
    if (failed) return;
  }
}

}  // namespace ui
