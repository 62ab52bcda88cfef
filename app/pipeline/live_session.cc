#include "app/pipeline/live_session.h"

#include <algorithm>

#include "codec/camera_coder.h"

namespace app {

void LiveSession::Count(const ibr::CameraPose& pose, double residualPixels,
                        const ibr::Camera& camera) {
  const ibr::Clock::time_point now = ibr::Clock::now();
  if (lastTime_) fps_ = 1000.0 / std::max(1e-3, ibr::Ms(*lastTime_, now));
  lastTime_ = now;
  residual_ = 100.0 * residualPixels / (static_cast<double>(camera.width()) * camera.height());
  last_ = pose;
  recorded_.push_back(pose);
  ++count_;
}

const ibr::EncodedFrame* LiveSession::Show(const ibr::CameraPose& pose) {
  if (video_ || (last_ && *last_ == pose)) return nullptr;  // a redraw: the image stands
  auto camera = ibr::Camera::FromPose(pose);
  if (!camera.ok()) return nullptr;
  if (!encoder_)
    encoder_ = std::make_unique<ibr::Encoder>(*scene_->caster, scene_->bounds, scene_->encoder);
  ibr::EncodedFrame frame = encoder_->Encode(*camera);
  Count(pose, static_cast<double>(frame.residualPixels), *camera);
  if (frame.type == ibr::FrameType::kIFrame) {
    ++iframes_;
    references_[frame.referenceId] = std::make_shared<ibr::Frame>(frame.finalImage);
    while (references_.size() > kKeptReferences) references_.erase(references_.begin());
  }
  frames_.push_back(std::move(frame));
  if (frames_.size() > kKeptFrames) frames_.erase(frames_.begin());
  return &frames_.back();
}

// The encoder as `ibrac serve --coding video` makes it for this scene, and a client's decoder.
ibr::Status LiveSession::StartVideo(const ibr::Camera& camera) {
  videoEncoder_.reset();
  videoDecoder_.reset();
  codec::ArchiveHeader& header = videoHeader_;
  header = scene_->Header();
  header.width = camera.width(), header.height = camera.height();
  SetVideoCoding(*video_, &header);
  auto settings = VideoSettingsFrom(*video_, &header.layout);
  if (!settings.ok()) return settings.status();
  auto encoder =
      codec::VideoEncoder::Create(*scene_->caster, header.Video(), ForScene(*settings, *scene_));
  if (!encoder.ok()) return encoder.status();
  auto decoder = codec::VideoDecoder::Create(header.Video());
  if (!decoder.ok()) return decoder.status();
  videoEncoder_ = std::move(encoder).value();
  videoDecoder_ = std::move(decoder).value();
  for (auto& c : videoCameras_) c.reset();
  return ibr::Status::Ok();
}

ibr::StatusOr<const LiveSession::VideoShown*> LiveSession::ShowVideo(const ibr::CameraPose& pose) {
  if (!video_ || (last_ && *last_ == pose)) return nullptr;  // a redraw: the image stands
  // binary32 values, as a pose travels to a server (docs/protocol.md)
  auto camera = ibr::Camera::FromPose(codec::Binary32Pose(pose));
  if (!camera.ok()) return nullptr;
  // A stream has one image size: another size begins a new one (a key frame).
  if (!videoEncoder_ || camera->width() != videoHeader_.width ||
      camera->height() != videoHeader_.height)
    IBR_RETURN_IF_ERROR(StartVideo(*camera));
  auto encoded = videoEncoder_->Encode(*camera);
  if (!encoded.ok()) return encoded.status();
  // The client's side: the payload as a server sends it, parsed and decoded.
  const codec::VideoStreamInfo& info = videoEncoder_->info();
  std::optional<ibr::Camera>(&c)[3] = videoCameras_;  // the frame before, and the two before it
  const codec::VideoPayloadContext context = videoHeader_.FrameContext(
      c[0] ? &*c[0] : nullptr, videoLastIndex_,
      codec::PoseHistory{c[1] ? &*c[1] : nullptr, c[2] ? &*c[2] : nullptr});
  const std::vector<uint8_t> payload = codec::EncodeVideoPayload(encoded->frame, context);
  auto parsed = codec::ParseVideoPayload(payload, info.width, info.height, context);
  if (!parsed.ok()) return parsed.status();
  auto decoded = videoDecoder_->Decode(*parsed);
  if (!decoded.ok()) return decoded.status();
  if (decoded->color != encoded->finalImage.color)
    return ibr::Status(ibr::StatusCode::kInternal, "the client's frame differs from the server's");
  c[2] = c[1], c[1] = c[0], c[0] = encoded->frame.camera;
  videoLastIndex_ = encoded->frame.frameIndex;
  Count(pose, static_cast<double>(encoded->possibleHits), *camera);
  iframes_ += encoded->frame.anchor;
  videoShown_.emplace(
      VideoShown{std::move(encoded).value(), payload.size(), videoDecoder_->Previewer()});
  return &*videoShown_;
}

void LiveSession::Restart(Scene& scene) {
  scene_ = &scene;
  last_.reset();
  encoder_.reset();
  videoEncoder_.reset();
  videoDecoder_.reset();
  references_.clear();
}

std::shared_ptr<const ibr::Frame> LiveSession::Reference(uint32_t id) const {
  auto it = references_.find(id);
  return it == references_.end() ? nullptr : it->second;
}

}  // namespace app
