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

std::optional<LiveWorker::Shown> LiveWorker::ShowPaper(const ibr::CameraPose& pose) {
  const ibr::EncodedFrame* f = session_->Show(pose);
  if (!f) return std::nullopt;
  Shown shown;
  shown.final = f->finalImage;
  if (auto ref = session_->Reference(f->referenceId)) shown.reference = *ref;
  if (f->type == ibr::FrameType::kIFrame) shown.iframe = f->iframe, shown.iframeId = f->referenceId;
  shown.extracted = ExtractedImage(*f);
  shown.residual = ResidualImage(*f, background_);
  Counters(&shown);
  return shown;
}

std::optional<LiveWorker::Shown> LiveWorker::ShowVideo(const ibr::CameraPose& pose) {
  auto v = session_->ShowVideo(pose);
  Shown shown;
  if (!v.ok()) {
    shown.error = v.status().message();
    return shown;
  }
  if (!*v) return std::nullopt;
  shown.final = (*v)->encoded.finalImage;
  shown.previewer = (*v)->previewer;
  shown.bytes = (*v)->bytes;
  Counters(&shown);
  return shown;
}

void LiveWorker::Counters(Shown* shown) const {
  shown->framesPerSecond = session_->framesPerSecond();
  shown->residualPercent = session_->residualPercent();
  shown->iframes = session_->iframes();
  shown->count = session_->count();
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
      shown = session_->video() ? ShowVideo(pose) : ShowPaper(pose);
      if (shown) shown->pose = pose;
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
