// Fuzz target: the network message parser and the payloads of both directions' small messages
// (HELO, POSE; the WLCM and a VFRM's fields as a client parses them), fed in pieces.
#include <cstdint>

#include "codec/net_message.h"
#include "codec/warp_video.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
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
    }
  }
  return 0;
}
