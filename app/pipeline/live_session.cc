#include "app/pipeline/live_session.h"

#include <algorithm>

namespace app {

const ibr::EncodedFrame* LiveSession::Show(const ibr::CameraPose& pose) {
  if (last_ && *last_ == pose) return nullptr;  // a redraw: the image stands
  auto camera = ibr::Camera::FromPose(pose);
  if (!camera.ok()) return nullptr;
  if (!encoder_)
    encoder_ = std::make_unique<ibr::Encoder>(*scene_->caster, scene_->bounds, scene_->encoder);
  ibr::EncodedFrame frame = encoder_->Encode(*camera);
  const ibr::Clock::time_point now = ibr::Clock::now();
  if (lastTime_) fps_ = 1000.0 / std::max(1e-3, ibr::Ms(*lastTime_, now));
  lastTime_ = now;
  residual_ =
      100.0 * frame.residualPixels / (static_cast<double>(camera->width()) * camera->height());
  if (frame.type == ibr::FrameType::kIFrame) {
    ++iframes_;
    references_[frame.referenceId] = std::make_shared<ibr::Frame>(frame.finalImage);
    while (references_.size() > kKeptReferences) references_.erase(references_.begin());
  }
  last_ = pose;
  recorded_.push_back(pose);
  ++count_;
  frames_.push_back(std::move(frame));
  if (frames_.size() > kKeptFrames) frames_.erase(frames_.begin());
  return &frames_.back();
}

void LiveSession::Restart(Scene& scene) {
  scene_ = &scene;
  last_.reset();
  encoder_.reset();
  references_.clear();
}

std::shared_ptr<const ibr::Frame> LiveSession::Reference(uint32_t id) const {
  auto it = references_.find(id);
  return it == references_.end() ? nullptr : it->second;
}

}  // namespace app
