// RemoteSession: the client side of a session. Links no volume code: R_I, the codec and
// sockets only.
#include "app/remote/remote_client.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <sstream>

#include <fmt/core.h>

#include "codec/byte_io.h"
#include "codec/frame_payload.h"
#include "ibr/camera_path.h"
#include "ibr/stopwatch.h"

namespace app {

using ibr::Status;
using ibr::StatusCode;

namespace {
std::string ErrorText(const codec::Message& m) {
  auto e = codec::ParseError(m.payload);
  return e.ok() ? e->text : e.status().message();
}

// An IFRM, PFRM or (a video-coded session's) VFRM message as a stored frame.
ibr::StatusOr<codec::StoredFrame> ParseFrameMessage(const codec::Message& m,
                                                    const codec::ArchiveHeader& h,
                                                    const codec::VideoPayloadContext& previous) {
  const bool video = h.coding == codec::Coding::kVideo;
  const bool bounded = m.type == codec::MessageType::kBoundedVideoFrame;
  if (video != (m.type == codec::MessageType::kVideoFrame || bounded) ||
      (!video && m.type != codec::MessageType::kIFrame && m.type != codec::MessageType::kPredicted))
    return Status(StatusCode::kCorrupt, "unexpected message from the server");
  if (bounded) return codec::ParseBoundedVideoFramePayload(m.payload, h.width, h.height, previous);
  if (video) return codec::ParseVideoFramePayload(m.payload, h.width, h.height, previous);
  return codec::ParseFramePayload(m.type == codec::MessageType::kIFrame, m.payload, h.width,
                                  h.height, h.Prediction().objectIds);
}
}  // namespace

RemoteSession::~RemoteSession() {
  if (socket_) (void)socket_->Send(codec::MessageType::kBye, {});
}

ibr::StatusOr<std::unique_ptr<RemoteSession>> RemoteSession::Open(const RemoteOptions& o) {
  auto socket =
      MessageSocket::Connect(o.address, o.tls, codec::kMaxServerPayload, o.timeoutSeconds);
  if (!socket.ok()) return socket.status();
  std::unique_ptr<RemoteSession> s(new RemoteSession);
  s->socket_ = std::move(*socket);
  IBR_RETURN_IF_ERROR(s->socket_->Send(codec::MessageType::kHello,
                                       codec::EncodeHello(o.token, o.volume, o.series)));
  auto welcome = s->socket_->Receive();
  if (!welcome.ok()) return welcome.status();
  if (welcome->type == codec::MessageType::kError)
    return Status(StatusCode::kInvalidArgument, "server: " + ErrorText(*welcome));
  if (welcome->type != codec::MessageType::kWelcome || welcome->payload.size() < 8)
    return Status(StatusCode::kCorrupt, "the server did not welcome us");
  auto parsed = codec::ParseWelcome(welcome->payload);
  if (!parsed.ok()) return parsed.status();
  s->sessionId_ = parsed->session;
  s->header_ = std::move(parsed->header);
  s->decoder_.emplace(s->header_);
  return s;
}

ibr::StatusOr<std::vector<codec::StudyEntry>> ListStudies(const RemoteOptions& o) {
  auto socket =
      MessageSocket::Connect(o.address, o.tls, codec::kMaxServerPayload, o.timeoutSeconds);
  if (!socket.ok()) return socket.status();
  IBR_RETURN_IF_ERROR((*socket)->Send(codec::MessageType::kHello,
                                      codec::EncodeHello(o.token, codec::kListStudies)));
  auto m = (*socket)->Receive();
  if (!m.ok()) return m.status();
  if (m->type == codec::MessageType::kError)
    return Status(StatusCode::kInvalidArgument, "server: " + ErrorText(*m));
  if (m->type != codec::MessageType::kStudies)
    return Status(StatusCode::kCorrupt, "the server sent no study list");
  (void)(*socket)->Send(codec::MessageType::kBye, {});
  return codec::ParseStudyList(m->payload);
}

Status RemoteSession::SendPose(const ibr::CameraPose& pose) {
  return socket_->Send(codec::MessageType::kPose, codec::EncodePose(pose));
}

ibr::StatusOr<ibr::Frame> RemoteSession::Preview(const ibr::Camera& camera, int step) const {
  std::lock_guard lock(decoderMutex_);
  return decoder_->Preview(camera, step);
}

Status RemoteSession::RequestIFrame() { return socket_->Send(codec::MessageType::kIRequest, {}); }

ibr::StatusOr<RemoteSession::Received> RemoteSession::ReceiveFrame(ibr::ExtractedImage* extracted) {
  auto m = socket_->Receive();
  if (!m.ok()) return m.status();
  if (m->type == codec::MessageType::kError)
    return Status(StatusCode::kIoError, "server: " + ErrorText(*m));
  const codec::VideoPayloadContext context = header_.FrameContext(
      lastCamera_ ? &*lastCamera_ : nullptr, lastIndex_, codec::PoseHistoryOf(earlierCameras_));
  auto stored = ParseFrameMessage(*m, header_, context);
  if (!stored.ok()) return stored.status();
  earlierCameras_[1] = earlierCameras_[0];
  earlierCameras_[0] = lastCamera_;
  lastCamera_ = stored->camera;
  lastIndex_ = stored->frameIndex;
  std::unique_lock lock(decoderMutex_);
  auto frame = decoder_->Decode(*stored, extracted);
  if (frame.ok()) decoder_->SetShown(*frame);  // what the next preview falls back to
  lock.unlock();
  if (!frame.ok()) return frame.status();
  Received out{std::move(*frame)};
  out.iframe = stored->type == codec::ChunkFrameType::kIFrame;
  out.index = stored->frameIndex;
  out.residualPixels = stored->residualPixels;
  out.checksum = stored->checksum;
  out.bytes = m->payload.size() + 12;
  return out;
}

}  // namespace app
