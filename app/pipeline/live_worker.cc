#include "app/pipeline/live_worker.h"

#include "app/pipeline/plate_images.h"
#include "codec/archive_decoder.h"
#include "ibr/image_metrics.h"

namespace app {

void LivePreview::SetIFrame(std::shared_ptr<const ibr::Frame> iframe) {
  renderer_.reset();
  iframe_ = std::move(iframe);
  if (iframe_) renderer_ = std::make_unique<ibr::ImageBasedRenderer>(*iframe_, bounds_, settings_);
}

ibr::StatusOr<ibr::Frame> LivePreview::Show(const ibr::Camera& camera,
                                            const ibr::Frame* shown) const {
  if (!renderer_) return ibr::Status(ibr::StatusCode::kNotFound, "no I-frame yet");
  const int step = codec::PreviewStep(camera.width(), camera.height());
  auto coarse = ibr::Camera::FromPose(ibr::CoarsePose(camera, step));
  if (!coarse.ok()) return coarse.status();
  ibr::ExtractedImage extracted(*coarse);
  renderer_->Extract(&extracted);
  ibr::Frame frame = ibr::FillPossibleHits(extracted, iframe_.get(), shown);
  return step > 1 ? ibr::Enlarged(frame, camera, step) : frame;
}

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
        if (f->type == ibr::FrameType::kIFrame) shown->iframe = f->iframe;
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
