// Fuzz target: the network message parser and the payloads of both directions' small messages
// (HELO, POSE; the WLCM, the ERRR, a VFRM's fields and the STDY study list as a client parses
// them), fed in pieces.
#include <cstdint>

#include "codec/frame_payload.h"
#include "codec/net_message.h"
#include "codec/study_list.h"
#include "codec/warp_video.h"
#include "ibr/camera.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // The camera a VFRM's camera change applies to (the frame before it in a session).
  static const ibr::Camera previous = [] {
    ibr::CameraPose p;
    p.eye = {0, -200, 0}, p.target = {0, 0, 0}, p.up = {0, 0, 1};
    p.fovYDegrees = 30, p.width = 64, p.height = 64;
    return *ibr::Camera::FromPose(p);
  }();
  codec::MessageParser parser(codec::kMaxClientPayload);
  size_t at = 0, piece = size ? 1 + data[0] % 17 : 1;
  while (at < size) {
    size_t n = std::min(piece, size - at);
    parser.Feed({data + at, n});
    at += n;
    while (true) {
      auto m = parser.Next();
      if (!m.ok()) break;
      (void)codec::DecodeHello(m->payload);
      (void)codec::DecodePose(m->payload);
      (void)codec::ParseWelcome(m->payload);
      (void)codec::ParseVideoPayload(m->payload, 64, 64);
      (void)codec::ParseVideoPayload(m->payload, 64, 64, {false, &previous, 0});
      (void)codec::ParseVideoPayload(m->payload, 64, 64, {true, &previous, 0});
      (void)codec::ParseVideoPayload(m->payload, 64, 64,
                                     {true, &previous, 0, true, {&previous, &previous}});
      (void)codec::ParseBoundedVideoFramePayload(
          m->payload, 64, 64, {true, &previous, 0, true, {&previous, &previous}});
      (void)codec::ParseStudyList(m->payload);
      if (auto e = codec::ParseError(m->payload); e.ok()) {
        for (char c : e->text)
          if (static_cast<unsigned char>(c) < 0x20) __builtin_trap();  // must be one line
      }
    }
  }
  return 0;
}
