// Decodes a raw sequence dump (codec/raw_sequence.h) with the decoder side alone and checks
// every predicted frame's final-image checksum. Built three times by tests/CMakeLists.txt: with
// the project's flags, with -O0 and with -O3 -march=native, so the encoder's frames must come
// out bit for bit from differently optimised decoders (DESIGN.md rule 4).
#include <cstdio>

#include "codec/raw_sequence.h"
#include "ibr/decoder.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: decode_check SEQUENCE.raw\n");
    return 2;
  }
  auto seq = codec::ReadRawSequence(argv[1]);
  if (!seq.ok()) {
    std::fprintf(stderr, "decode_check: %s\n", seq.status().message().c_str());
    return 1;
  }
  ibr::Decoder decoder(seq->bounds, seq->prediction);
  int predicted = 0;
  for (size_t i = 0; i < seq->frames.size(); ++i) {
    const codec::RawFrame& f = seq->frames[i];
    if (f.type == ibr::FrameType::kIFrame) {
      decoder.AddIFrame(f.referenceId, f.iframe);
      continue;
    }
    auto decoded = decoder.DecodePredicted(f.referenceId, f.camera, f.residual, f.checksum);
    if (!decoded.ok()) {
      std::fprintf(stderr, "decode_check: frame %zu: %s\n", i, decoded.status().message().c_str());
      return 1;
    }
    ++predicted;
  }
  std::printf("%zu frames, %d predicted: every final image matches the encoder's checksum\n",
              seq->frames.size(), predicted);
  return predicted > 0 ? 0 : 1;
}
