// `ibrac serve`: the server side. Each session has its own encoder (and so its own I-frames);
// R_M and the volume are shared, read-only.
#include <atomic>
#include <cstdio>
#include <thread>

#include <fmt/core.h>

#include "app/command_util.h"
#include "app/remote.h"
#include "app/remote_io.h"
#include "codec/archive.h"
#include "codec/byte_io.h"
#include "codec/frame_payload.h"

namespace app {

namespace {

void SendError(MessageSocket* s, uint32_t code, const std::string& text) {
  codec::ByteWriter w;
  w.U32(code);
  w.Bytes(std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
  (void)s->Send(codec::MessageType::kError, w.bytes());
}

struct Served {
  Scene scene;
  codec::ArchiveHeader header;
};

void Session(MessageSocket& sock, uint32_t id, const std::vector<Served>& served,
             const std::string& token) {
  if (!sock.ServerHandshake().ok()) return;
  auto hello = sock.Receive();
  if (!hello.ok() || hello->type != codec::MessageType::kHello) {
    if (hello.ok()) SendError(&sock, 1, "expected HELO");
    return;
  }
  auto claimed = codec::DecodeHello(hello->payload);
  if (!claimed.ok()) {
    SendError(&sock, 2, claimed.status().message());
    return;
  }
  if (!codec::ConstantTimeEquals(claimed->token, token)) {
    SendError(&sock, 3, "authentication failed");
    return;
  }
  if (claimed->volume >= served.size()) {
    SendError(&sock, 7,
              fmt::format("no volume {}: this server has {} (0..{})", claimed->volume,
                          served.size(), served.size() - 1));
    return;
  }
  const Scene& scene = served[claimed->volume].scene;
  const codec::ArchiveHeader& header = served[claimed->volume].header;
  codec::ByteWriter welcome;
  welcome.U32(codec::kProtocolVersion);
  welcome.U32(id);
  welcome.Bytes(codec::EncodeHeaderPayload(header));
  if (!sock.Send(codec::MessageType::kWelcome, welcome.bytes()).ok()) return;
  ibr::Encoder encoder(*scene.caster, scene.bounds, scene.encoder);
  bool forceIFrame = false;
  uint32_t index = 0;
  while (true) {
    auto m = sock.Receive();
    if (!m.ok()) return;  // timeout, disconnect or a malformed stream: the session ends
    // Poses that queued up while we rendered are stale: keep only the newest.
    while (m->type == codec::MessageType::kPose) {
      auto next = sock.ReceiveBuffered();
      if (!next.ok()) break;
      m = std::move(next);
    }
    if (m->type == codec::MessageType::kBye) return;
    if (m->type == codec::MessageType::kIRequest) {
      forceIFrame = true;
      continue;
    }
    if (m->type != codec::MessageType::kPose) {
      SendError(&sock, 4, "unexpected message");
      return;
    }
    auto pose = codec::DecodePose(m->payload);
    if (!pose.ok() || pose->width != header.width || pose->height != header.height) {
      SendError(&sock, 5,
                pose.ok() ? "pose size differs from the session's" : pose.status().message());
      return;
    }
    auto cam = ibr::Camera::FromPose(*pose);
    ibr::EncodedFrame enc = forceIFrame ? encoder.EncodeIFrame(*cam) : encoder.Encode(*cam);
    forceIFrame = false;
    std::vector<uint8_t> payload =
        enc.type == ibr::FrameType::kIFrame
            ? codec::EncodeIFramePayload(index, enc.referenceId, *enc.iframe, enc.checksum,
                                         scene.iframeStep, codec::Entropy::kZstd,
                                         header.depthQuantum)
            : codec::EncodePredictedPayload(index, enc.referenceId, enc.finalImage, enc.order,
                                            enc.residual, enc.checksum,
                                            codec::ResidualCoder::kPredictedZstd);
    if (!sock.Send(enc.type == ibr::FrameType::kIFrame ? codec::MessageType::kIFrame
                                                       : codec::MessageType::kPredicted,
                   payload)
             .ok())
      return;
    ++index;
  }
}

}  // namespace

int RunServe(const ServeOptions& o) {
  std::string host;
  int port = 0;
  if (!SplitAddress(o.listen, &host, &port)) return Fail("--listen must be HOST:PORT");
  auto token = ReadToken(o.tokenFile);
  if (!token.ok()) return Fail(token.status().message());
  // Every volume the server will ever reach, loaded now; a client names one by its index.
  std::vector<Served> served;
  std::vector<std::string> volumes{o.scene.volume};
  volumes.insert(volumes.end(), o.moreVolumes.begin(), o.moreVolumes.end());
  for (const std::string& v : volumes) {
    SceneOptions so = o.scene;
    so.volume = v;
    auto scene = PrepareScene(so);
    if (!scene.ok()) return Fail(v + ": " + scene.status().message());
    const codec::ArchiveHeader header = scene->Header();
    fmt::print("volume {}: {} ({}x{} frames)\n", served.size(), v, header.width, header.height);
    served.push_back({std::move(*scene), header});
  }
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
        if (sock->ServerHandshake().ok()) SendError(sock.get(), 6, "server full");
      }).detach();
      continue;
    }
    ++active;
    std::thread([sock, id = next++, &served, t = *token, &active] {
      Session(*sock, id, served, t);
      --active;
    }).detach();
  }
}

}  // namespace app
