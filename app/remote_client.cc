// `ibrac connect`: the client side. Links no volume code: R_I, the codec and sockets only.
#include <asio.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include <fmt/core.h>

#include "app/png_writer.h"
#include "app/remote.h"
#include "app/remote_io.h"
#include "codec/archive.h"
#include "codec/archive_decoder.h"
#include "codec/byte_io.h"
#include "ibr/camera_path.h"

namespace app {

namespace {
int ClientFail(const std::string& m) {
  std::fprintf(stderr, "ibrac connect: %s\n", m.c_str());
  return 1;
}
}  // namespace

int RunConnect(const ConnectOptions& o) {
  std::string host;
  int port = 0;
  if (!SplitAddress(o.address, &host, &port) || port == 0) return ClientFail("address must be HOST:PORT");
  auto token = ReadToken(o.tokenFile);
  if (!token.ok()) return ClientFail(token.status().message());
  int fd = -1;
  try {
    asio::io_context io;
    asio::ip::tcp::resolver resolver(io);
    asio::ip::tcp::socket socket(io);
    asio::connect(socket, resolver.resolve(host, std::to_string(port)));
    fd = socket.release();
  } catch (const std::exception& e) {
    return ClientFail("cannot connect to " + o.address + ": " + e.what());
  }
  MessageSocket sock(fd, codec::kMaxServerPayload, o.timeoutSeconds);
  if (auto s = sock.Send(codec::MessageType::kHello, codec::EncodeHello(*token)); !s.ok())
    return ClientFail(s.message());
  auto welcome = sock.Receive();
  if (!welcome.ok()) return ClientFail(welcome.status().message());
  auto errorText = [](const codec::Message& m) {
    codec::ByteReader r(m.payload);
    r.U32();
    return std::string(m.payload.begin() + std::min<size_t>(4, m.payload.size()), m.payload.end());
  };
  if (welcome->type == codec::MessageType::kError) return ClientFail("server: " + errorText(*welcome));
  if (welcome->type != codec::MessageType::kWelcome || welcome->payload.size() < 8)
    return ClientFail("the server did not welcome us");
  auto header = codec::ParseHeaderPayload(std::span(welcome->payload).subspan(8));
  if (!header.ok()) return ClientFail(header.status().message());
  ibr::StatusOr<ibr::CameraPath> path = ibr::Status(ibr::StatusCode::kInternal, "");
  if (!o.path.empty()) {
    path = ibr::LoadCameraPath(o.path, header->bounds, header->width, header->height);
  } else {
    ibr::OrbitParams op;
    op.frames = o.frames;
    path = ibr::GenerateOrbit(op, header->bounds, header->width, header->height);
  }
  if (!path.ok()) return ClientFail(path.status().message());
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) return ClientFail("cannot create " + o.out);
  codec::StreamDecoder decoder(*header);
  double totalMs = 0, previewMs = 0;
  size_t i = 0, previews = 0;
  for (; i < path->poses.size(); ++i) {
    auto t0 = std::chrono::steady_clock::now();
    if (auto s = sock.Send(codec::MessageType::kPose, codec::EncodePose(path->poses[i])); !s.ok())
      return ClientFail(s.message());
    // While the server renders the residual: the extracted image of the new pose, at once.
    if (auto cam = ibr::Camera::FromPose(path->poses[i]); cam.ok()) {
      auto shown = decoder.Preview(*cam);
      if (shown.ok()) {
        previewMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        ++previews;
        if (o.preview) {
          std::string file = (std::filesystem::path(o.out) / fmt::format("frame_{:04d}_preview.png", i)).string();
          if (auto s = WritePng(*shown, file); !s.ok()) return ClientFail(s.message());
        }
      }
    }
    auto m = sock.Receive();
    if (!m.ok()) return ClientFail(fmt::format("frame {}: {}", i, m.status().message()));
    if (m->type == codec::MessageType::kError) return ClientFail("server: " + errorText(*m));
    if (m->type != codec::MessageType::kIFrame && m->type != codec::MessageType::kPredicted)
      return ClientFail("unexpected message from the server");
    auto stored = codec::ParseFramePayload(m->type == codec::MessageType::kIFrame, m->payload,
                                           header->width, header->height);
    if (!stored.ok()) return ClientFail(stored.status().message());
    auto frame = decoder.Decode(*stored);
    if (!frame.ok()) return ClientFail(fmt::format("frame {}: {}", i, frame.status().message()));
    double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    totalMs += ms;
    std::string file = (std::filesystem::path(o.out) / fmt::format("frame_{:04d}.png", i)).string();
    if (auto s = WritePng(*frame, file); !s.ok()) return ClientFail(s.message());
    if (!o.quiet)
      fmt::print("frame {:4d}  {}  {:8d} bytes  {:7.1f} ms pose to final image  crc {:08x} ok\n", i,
                 stored->type == codec::ChunkFrameType::kIFrame ? 'I' : 'P', m->payload.size() + 12,
                 ms, stored->checksum);
  }
  (void)sock.Send(codec::MessageType::kBye, {});
  fmt::print("{} frames from {}, every checksum matches; {} bytes in, {} out; {:.1f} ms per frame "
             "from pose to final image, {:.1f} ms to the immediate preview ({} frames)\n",
             i, o.address, sock.bytesIn(), sock.bytesOut(), i ? totalMs / i : 0.0,
             previews ? previewMs / previews : 0.0, previews);
  return 0;
}

}  // namespace app
