// `ibrac connect` and RemoteSession: the client side. Links no volume code: R_I, the codec and
// sockets only.
#include "app/remote_client.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <sstream>

#include <fmt/core.h>

#include "app/connect.h"
#include "app/png_writer.h"
#include "codec/byte_io.h"
#include "codec/frame_payload.h"
#include "ibr/camera_path.h"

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
                                                    const ibr::Camera* previous) {
  const bool video = h.coding == codec::Coding::kVideo;
  if (video != (m.type == codec::MessageType::kVideoFrame) ||
      (!video && m.type != codec::MessageType::kIFrame && m.type != codec::MessageType::kPredicted))
    return Status(StatusCode::kCorrupt, "unexpected message from the server");
  if (video) return codec::ParseVideoFramePayload(m.payload, h.width, h.height, previous);
  return codec::ParseFramePayload(m.type == codec::MessageType::kIFrame, m.payload, h.width,
                                  h.height);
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

ibr::StatusOr<ibr::Frame> RemoteSession::Preview(const ibr::Camera& camera) const {
  std::lock_guard lock(decoderMutex_);
  return decoder_->Preview(camera);
}

Status RemoteSession::RequestIFrame() { return socket_->Send(codec::MessageType::kIRequest, {}); }

ibr::StatusOr<RemoteSession::Received> RemoteSession::ReceiveFrame(ibr::ExtractedImage* extracted) {
  auto m = socket_->Receive();
  if (!m.ok()) return m.status();
  if (m->type == codec::MessageType::kError)
    return Status(StatusCode::kIoError, "server: " + ErrorText(*m));
  auto stored = ParseFrameMessage(*m, header_, lastCamera_ ? &*lastCamera_ : nullptr);
  if (!stored.ok()) return stored.status();
  lastCamera_ = stored->camera;
  std::unique_lock lock(decoderMutex_);
  auto frame = decoder_->Decode(*stored, extracted);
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

namespace {

int ClientFail(const std::string& m) {
  std::fprintf(stderr, "ibrac connect: %s\n", m.c_str());
  return 1;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t k = static_cast<size_t>(std::ceil(q * v.size())) - (q > 0 ? 1 : 0);
  return v[std::min(k, v.size() - 1)];
}

// Rotates `p` about the unit `axis` through `origin` by `degrees` (Rodrigues).
ibr::Vec3 Rotate(ibr::Vec3 p, ibr::Vec3 origin, ibr::Vec3 axis, double degrees) {
  const double a = degrees * M_PI / 180.0, c = std::cos(a), s = std::sin(a);
  ibr::Vec3 v = p - origin;
  return origin + v * c + ibr::Cross(axis, v) * s + axis * (ibr::Dot(axis, v) * (1 - c));
}

// One line of `--interactive` input to a new pose. False for an unknown command.
bool ApplyCommand(const std::string& line, ibr::CameraPose* pose, bool* iframe, bool* quit) {
  std::istringstream in(line);
  std::string verb;
  double amount = 0;
  in >> verb;
  if (verb == "quit" || verb == "q") return *quit = true;
  if (verb == "iframe") return *iframe = true;
  if (!(in >> amount)) return false;
  ibr::Vec3 up = ibr::Normalize(pose->up);
  if (verb == "orbit") {
    pose->eye = Rotate(pose->eye, pose->target, up, amount);
  } else if (verb == "tilt") {
    ibr::Vec3 right = ibr::Normalize(ibr::Cross(pose->target - pose->eye, up));
    pose->eye = Rotate(pose->eye, pose->target, right, amount);
    pose->up = Rotate(pose->up, {0, 0, 0}, right, amount);
  } else if (verb == "zoom" && amount > 0) {
    pose->eye = pose->target + (pose->eye - pose->target) * (1.0 / amount);
  } else {
    return false;
  }
  return true;
}

}  // namespace

namespace {

using ShowPose = std::function<Status(const ibr::CameraPose&, bool, const std::string&)>;

// `connect --interactive`: a first orbit pose, then commands on stdin move the camera.
ibr::StatusOr<size_t> PlayInteractive(const codec::ArchiveHeader& header, const ShowPose& show) {
  ibr::OrbitParams op;
  op.frames = 1;
  auto start = ibr::GenerateOrbit(op, header.bounds, header.width, header.height);
  if (!start.ok()) return start.status();
  ibr::CameraPose pose = start->poses[0];
  IBR_RETURN_IF_ERROR(show(pose, false, "view"));
  size_t frames = 1;
  std::string line;
  while (std::getline(std::cin, line)) {
    bool iframe = false, quit = false;
    ibr::CameraPose next = pose;
    if (!ApplyCommand(line, &next, &iframe, &quit)) {
      std::fprintf(
          stderr,
          "ibrac connect: unknown command '%s' (orbit DEG, tilt DEG, zoom F, iframe, quit)\n",
          line.c_str());
      continue;
    }
    if (quit) break;
    if (!ibr::Camera::FromPose(next).ok()) {
      std::fprintf(stderr, "ibrac connect: that move gives no valid camera; ignored\n");
      continue;
    }
    pose = next;
    IBR_RETURN_IF_ERROR(show(pose, iframe, "view"));
    ++frames;
  }
  return frames;
}

// A camera path file or a generated orbit, every pose in turn.
ibr::StatusOr<size_t> PlayPath(const ConnectOptions& o, const codec::ArchiveHeader& header,
                               const ShowPose& show) {
  ibr::StatusOr<ibr::CameraPath> path = Status(StatusCode::kInternal, "");
  if (!o.path.empty()) {
    path = ibr::LoadCameraPath(o.path, header.bounds, header.width, header.height);
  } else {
    ibr::OrbitParams op;
    op.frames = o.frames;
    path = ibr::GenerateOrbit(op, header.bounds, header.width, header.height);
  }
  if (!path.ok()) return path.status();
  for (size_t k = 0; k < path->poses.size(); ++k)
    if (auto s = show(path->poses[k], false, fmt::format("frame_{:04d}", k)); !s.ok())
      return Status(s.code(), fmt::format("frame {}: {}", k, s.message()));
  return path->poses.size();
}

}  // namespace

// `connect --list`: one line per series (or JSON), patient data as the server's PACS has it.
int PrintStudies(const RemoteOptions& ro, bool json) {
  auto studies = ListStudies(ro);
  if (!studies.ok()) return ClientFail(studies.status().message());
  if (json) {
    const std::vector<uint8_t> text = codec::EncodeStudyList(*studies);
    fmt::print("{}\n", std::string(text.begin(), text.end()));
    return 0;
  }
  fmt::print("{:<24} {:<12} {:<8} {:<6} {:<28} {:>6}  {}\n", "patient", "id", "date", "mod.",
             "study / series", "files", "open with");
  for (const codec::StudyEntry& st : *studies) {
    fmt::print("{:<24} {:<12} {:<8} {:<6} {:<28}\n", st.patientName, st.patientId, st.studyDate,
               st.modalities, st.description);
    for (const codec::SeriesEntry& se : st.series)
      fmt::print("{:<24} {:<12} {:<8} {:<6} {:<28} {:>6}  {}\n", "", "", "", se.modality,
                 "  " + se.description, se.instances,
                 se.uid.empty() ? fmt::format("--volume {}", se.index) : "--series " + se.uid);
  }
  return 0;
}

int RunConnect(const ConnectOptions& o) {
  auto token = ReadToken(o.tokenFile);
  if (!token.ok()) return ClientFail(token.status().message());
  RemoteOptions ro{o.address, *token, o.tls, o.timeoutSeconds, o.volume, o.series};
  if (o.list) return PrintStudies(ro, o.json);
  std::unique_ptr<LinkShaper> shaper;
  if (o.shapeMbps > 0 || o.shapeDelayMs > 0) {
    auto started =
        LinkShaper::Start(o.address, o.shapeMbps > 0 ? o.shapeMbps : 1e6, o.shapeDelayMs);
    if (!started.ok()) return ClientFail(started.status().message());
    shaper = std::move(*started);
    ro.address = shaper->address();
  }
  auto session = RemoteSession::Open(ro);
  if (!session.ok()) return ClientFail(session.status().message());
  RemoteSession& remote = **session;
  const codec::ArchiveHeader& header = remote.header();
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) return ClientFail("cannot create " + o.out);

  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::time_point a) {
    return std::chrono::duration<double, std::milli>(Clock::now() - a).count();
  };
  std::vector<double> previewMs, finalMs, finalIMs, finalPMs;
  // Shows one pose: the extracted image at once, then the exact one when the server's arrives.
  auto show = [&](const ibr::CameraPose& pose, bool forceIFrame,
                  const std::string& name) -> Status {
    auto t0 = Clock::now();
    if (forceIFrame) IBR_RETURN_IF_ERROR(remote.RequestIFrame());
    IBR_RETURN_IF_ERROR(remote.SendPose(pose));
    if (auto cam = ibr::Camera::FromPose(pose); cam.ok()) {
      if (auto shown = remote.Preview(*cam); shown.ok()) {
        previewMs.push_back(ms(t0));
        if (o.preview || o.interactive)
          IBR_RETURN_IF_ERROR(
              WritePng(*shown, (std::filesystem::path(o.out) / (name + "_preview.png")).string()));
      }
    }
    auto got = remote.ReceiveFrame();
    if (!got.ok()) return got.status();
    double t = ms(t0);
    finalMs.push_back(t);
    (got->iframe ? finalIMs : finalPMs).push_back(t);
    IBR_RETURN_IF_ERROR(
        WritePng(got->frame, (std::filesystem::path(o.out) / (name + ".png")).string()));
    if (!o.quiet)
      fmt::print("{}  {}  {:8d} bytes  {:7.1f} ms pose to final image  crc {:08x} ok\n", name,
                 got->iframe ? 'I' : 'P', got->bytes, t, got->checksum);
    std::fflush(stdout);
    return Status::Ok();
  };

  auto played = o.interactive ? PlayInteractive(header, show) : PlayPath(o, header, show);
  if (!played.ok()) return ClientFail(played.status().message());
  const size_t frames = *played;
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / v.size();
  };
  fmt::print(
      "{} frames from {}{}, every checksum matches; {} bytes in, {} out; pose to final image "
      "mean {:.1f} ms (p50 {:.1f}, p99 {:.1f}; I-frames {:.1f}, predicted {:.1f}); to the "
      "immediate "
      "preview {:.2f} ms ({} frames)\n",
      frames, o.address, remote.tls() ? " over TLS" : "", remote.bytesIn(), remote.bytesOut(),
      mean(finalMs), Percentile(finalMs, 0.5), Percentile(finalMs, 0.99), mean(finalIMs),
      mean(finalPMs), mean(previewMs), previewMs.size());
  return 0;
}

}  // namespace app
