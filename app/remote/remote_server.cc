// `ibrac serve`: the server side. Each session has its own encoder (and so its own I-frames);
// R_M and the volume are shared, read-only.
#include <malloc.h>
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <thread>

#include <fmt/core.h>

#include "app/output/error_line.h"
#include "app/remote/remote.h"
#include "app/remote/remote_catalog.h"
#include "app/remote/remote_io.h"
#include "codec/archive.h"
#include "codec/byte_io.h"
#include "codec/frame_payload.h"
#include "ibr/stopwatch.h"

namespace app {

namespace {

void SendError(MessageSocket* s, codec::ErrorCode code, const std::string& text) {
  (void)s->Send(codec::MessageType::kError, codec::EncodeError(code, text));
}

// The next pose from the client (the newest of those queued), or nothing when the session
// ends. An IREQ sets *iframe.
std::optional<ibr::Camera> NextPose(MessageSocket& sock, const codec::ArchiveHeader& header,
                                    bool* iframe) {
  while (true) {
    auto m = sock.Receive();
    if (!m.ok()) return {};  // timeout, disconnect or a malformed stream: the session ends
    // Poses that queued up while we rendered are stale: keep only the newest.
    while (m->type == codec::MessageType::kPose) {
      auto next = sock.ReceiveBuffered();
      if (!next.ok()) break;
      m = std::move(next);
    }
    if (m->type == codec::MessageType::kBye) return {};
    if (m->type == codec::MessageType::kIRequest) {
      *iframe = true;
      continue;
    }
    if (m->type != codec::MessageType::kPose) {
      SendError(&sock, codec::ErrorCode::kUnexpectedMessage, "unexpected message");
      return {};
    }
    auto pose = codec::DecodePose(m->payload);
    if (!pose.ok() || pose->width != header.width || pose->height != header.height) {
      SendError(&sock, codec::ErrorCode::kBadPose,
                pose.ok() ? "pose size differs from the session's" : pose.status().message());
      return {};
    }
    return ibr::Camera::FromPose(*pose).value();
  }
}

// The paper's coding: I-frames and residuals from the session's own encoder.
void ServePaper(MessageSocket& sock, const Scene& scene, const codec::ArchiveHeader& header) {
  ibr::Encoder encoder(*scene.caster, scene.bounds, scene.encoder);
  bool forceIFrame = false;
  for (uint32_t index = 0;; ++index) {
    auto cam = NextPose(sock, header, &forceIFrame);
    if (!cam) return;
    ibr::EncodedFrame enc = forceIFrame ? encoder.EncodeIFrame(*cam) : encoder.Encode(*cam);
    forceIFrame = false;
    const bool iframe = enc.type == ibr::FrameType::kIFrame;
    std::vector<uint8_t> payload =
        iframe
            ? codec::EncodeIFramePayload(index, enc.referenceId, *enc.iframe, enc.checksum,
                                         scene.iframeStep, scene.planeCoding, header.depthQuantum)
            : codec::EncodePredictedPayload(index, enc.referenceId, enc.finalImage, enc.order,
                                            enc.residual, enc.checksum,
                                            codec::kDefaultResidualCoder);
    if (!sock.Send(iframe ? codec::MessageType::kIFrame : codec::MessageType::kPredicted, payload)
             .ok())
      return;
  }
}

// The video coding, low delay as it is (frames coded in order): one AV1 stream per session.
void ServeVideo(MessageSocket& sock, const Scene& scene, const codec::ArchiveHeader& header,
                const codec::VideoSettings& settings) {
  auto encoder =
      codec::VideoEncoder::Create(*scene.caster, header.Video(), ForScene(settings, scene));
  if (!encoder.ok()) {
    SendError(&sock, codec::ErrorCode::kVideoEncoderFailed, encoder.status().message());
    return;
  }
  bool anchor = false;
  // The cameras of the frames sent before: the next codes its change (and may predict it).
  std::optional<ibr::Camera> last, earlier[2];
  uint32_t lastIndex = 0;
  while (true) {
    auto cam = NextPose(sock, header, &anchor);
    if (!cam) return;
    if (anchor) (*encoder)->ForceAnchor();
    anchor = false;
    auto enc = (*encoder)->Encode(*cam);
    if (!enc.ok()) {
      SendError(&sock, codec::ErrorCode::kVideoEncoderFailed, enc.status().message());
      return;
    }
    const codec::VideoPayloadContext context =
        header.FrameContext(last ? &*last : nullptr, lastIndex, codec::PoseHistoryOf(earlier));
    std::vector<uint8_t> payload = codec::EncodeVideoPayload(enc->frame, context);
    const bool bounded = enc->correction.has_value();
    if (bounded)
      payload = codec::EncodeBoundedVideoPayload(payload, enc->frame.frameIndex, *enc->correction);
    if (!sock.Send(
                 bounded ? codec::MessageType::kBoundedVideoFrame : codec::MessageType::kVideoFrame,
                 payload)
             .ok())
      return;
    earlier[1] = earlier[0];
    earlier[0] = last;
    last = enc->frame.camera;
    lastIndex = enc->frame.frameIndex;
  }
}

// The study list (protocol 3), then BYE: the session ends.
void SendStudies(MessageSocket& sock, Catalog& catalog, uint32_t version) {
  if (version < 3) {
    SendError(&sock, codec::ErrorCode::kStudiesNeedProtocol3, "the study list needs protocol 3");
    return;
  }
  auto studies = catalog.Studies();
  if (!studies.ok()) {
    SendError(&sock, codec::ErrorCode::kPacsSearchFailed, studies.status().message());
    return;
  }
  if (sock.Send(codec::MessageType::kStudies, codec::EncodeStudyList(*studies)).ok())
    (void)sock.Send(codec::MessageType::kBye, {});
}

void Session(MessageSocket& sock, uint32_t id, Catalog& catalog, const std::string& token,
             const codec::VideoSettings* video) {
  if (!sock.ServerHandshake().ok()) return;
  auto hello = sock.Receive();
  if (!hello.ok() || hello->type != codec::MessageType::kHello) {
    if (hello.ok()) SendError(&sock, codec::ErrorCode::kExpectedHello, "expected HELO");
    return;
  }
  auto claimed = codec::DecodeHello(hello->payload);
  if (!claimed.ok()) {
    SendError(&sock, codec::ErrorCode::kMalformedHello, claimed.status().message());
    return;
  }
  if (!codec::ConstantTimeEquals(claimed->token, token)) {
    SendError(&sock, codec::ErrorCode::kAuthenticationFailed, "authentication failed");
    return;
  }
  if (claimed->volume == codec::kListStudies && claimed->series.empty())
    return SendStudies(sock, catalog, claimed->version);
  auto served = catalog.Open(*claimed);
  if (!served.ok()) {
    SendError(&sock,
              claimed->series.empty() ? codec::ErrorCode::kNoSuchVolume
                                      : codec::ErrorCode::kSeriesUnavailable,
              served.status().message());
    return;
  }
  if (video && claimed->version < 2) {
    SendError(&sock, codec::ErrorCode::kVideoNeedsProtocol2,
              "this server streams the video coding: the client needs protocol 2");
    return;
  }
  if (video && video->maxError >= 0 && claimed->version < 4) {
    SendError(&sock, codec::ErrorCode::kBoundNeedsProtocol4,
              "this server streams the error-bounded video coding: the client needs protocol 4");
    return;
  }
  const Served& s = **served;
  codec::Welcome welcome{claimed->version, id, s.header};
  if (!sock.Send(codec::MessageType::kWelcome, codec::EncodeWelcome(welcome)).ok()) return;
  if (video) {
    ServeVideo(sock, s.scene, s.header, *video);
  } else {
    ServePaper(sock, s.scene, s.header);
  }
}

// Lowers the priority of every thread of the process by n. Linux keeps one per thread and a new
// thread inherits its creator's, so later sessions and TBB workers follow; any thread a library
// started while loading is set here (OpenVDB's log4cplus started four when ibrac linked
// OpenImageIO).
bool LowerPriority(int n) {
  std::error_code ec;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    const int tid = std::atoi(task.path().filename().c_str());
    errno = 0;
    const int now = getpriority(PRIO_PROCESS, tid);
    if (now == -1 && errno != 0) continue;  // the thread has ended
    if (setpriority(PRIO_PROCESS, tid, std::min(19, now + n)) != 0 && errno != ESRCH) return false;
  }
  return !ec;
}

}  // namespace

int RunServe(const ServeOptions& o) {
  if (o.nice > 0 && !LowerPriority(o.nice)) return Fail("--nice: cannot lower the priority");
  std::string host;
  int port = 0;
  if (!SplitAddress(o.listen, &host, &port)) return Fail("--listen must be HOST:PORT");
  auto token = ReadToken(o.tokenFile);
  if (!token.ok()) return Fail(token.status().message());
  // The paper coding's stream carries no error-bounded layer: the bound would silently not hold
  // (and its I-frames would turn lossy with it). The video coding's does (VCOR, protocol 4).
  if (o.scene.maxError >= 0 && o.coding != "video")
    return Fail(
        "--max-error streams with --coding video only: the paper coding's stream has no "
        "error-bounded layer");
  std::optional<codec::VideoSettings> video;
  if (o.coding == "video") {
    codec::Av1Layout layout;
    auto settings = VideoSettingsFrom(o.video, &layout, o.scene.maxError);
    if (!settings.ok()) return Fail(settings.status().message());
    video = *settings;
  } else if (o.coding != "paper") {
    return Fail("--coding must be paper or video");
  }
  // The files, loaded now (a client names one by its index), and the PACS's series.
  auto catalog = Catalog::Create(o, [&](const Scene& scene) {
    codec::ArchiveHeader header = scene.Header();
    if (video) {
      SetVideoCoding(o.video, &header);
      header.layout = video->av1.layout;
    }
    return header;
  });
  if (!catalog.ok()) return Fail(catalog.status().message());
  auto listener = MessageListener::Open(o.listen, o.tls);
  if (!listener.ok()) return Fail(listener.status().message());
  fmt::print("listening on {}:{}{}\n", host, (*listener)->port(), o.tls.enabled() ? " (TLS)" : "");
  std::fflush(stdout);
  std::atomic<int> active{0};
  uint32_t next = 0;
  while (true) {
    auto accepted = (*listener)->Accept(codec::kMaxClientPayload, o.timeoutSeconds);
    if (!accepted.ok()) continue;  // e.g. the peer reset before we took it
    std::shared_ptr<MessageSocket> sock = std::move(*accepted);
    if (active.load() >= o.maxSessions) {
      std::thread([sock] {
        if (sock->ServerHandshake().ok())
          SendError(sock.get(), codec::ErrorCode::kServerFull, "server full");
      }).detach();
      continue;
    }
    ++active;
    std::thread([sock, id = next++, c = catalog->get(), t = *token, &active, &video] {
      Session(*sock, id, *c, t, video ? &*video : nullptr);
      // The frames' buffers stay in the heap while a session runs (app::KeepFrameBuffersInTheHeap);
      // what the ended one freed goes back to the kernel.
      malloc_trim(0);
      --active;
    }).detach();
  }
}

}  // namespace app
