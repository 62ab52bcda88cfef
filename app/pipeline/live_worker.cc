#include "app/pipeline/live_worker.h"

#include "app/pipeline/plate_images.h"

namespace app {

LiveWorker::LiveWorker(LiveSession& session, ibr::Rgba8 background, std::function<void()> done)
    : session_(&session),
      background_(background),
      done_(std::move(done)),
      worker_([this] { Run(); }) {}

LiveWorker::~LiveWorker() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  worker_.join();
}

void LiveWorker::Request(const ibr::CameraPose& pose) {
  {
    std::lock_guard lock(mutex_);
    pending_ = pose;
  }
  wake_.notify_one();
}

std::optional<LiveWorker::Shown> LiveWorker::Take() {
  std::lock_guard lock(mutex_);
  std::optional<Shown> shown = std::move(finished_);
  finished_.reset();
  return shown;
}

bool LiveWorker::idle() const {
  std::lock_guard lock(mutex_);
  return !busy_ && !pending_ && !finished_;
}

void LiveWorker::Run() {
  while (true) {
    ibr::CameraPose pose;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || pending_; });
      if (stop_) return;
      pose = *pending_;
      pending_.reset();
      busy_ = true;
    }
    std::optional<Shown> shown;
    {
      std::lock_guard lock(sessionMutex_);
      if (const ibr::EncodedFrame* f = session_->Show(pose)) {
        shown.emplace();
        shown->final = f->finalImage;
        if (auto ref = session_->Reference(f->referenceId)) shown->reference = *ref;
        if (f->type == ibr::FrameType::kIFrame)
          shown->iframe = f->iframe, shown->iframeId = f->referenceId;
        shown->extracted = ExtractedImage(*f);
        shown->residual = ResidualImage(*f, background_);
        shown->framesPerSecond = session_->framesPerSecond();
        shown->residualPercent = session_->residualPercent();
        shown->iframes = session_->iframes();
        shown->count = session_->count();
      }
    }
    {
      std::lock_guard lock(mutex_);
      busy_ = false;
      if (shown) finished_ = std::move(shown);
    }
    done_();
  }
}

}  // namespace app
