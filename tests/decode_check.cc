// Decodes a raw sequence dump (codec/raw_sequence.h) with the decoder side alone and checks
// every predicted frame's final-image checksum. Built three times by tests/CMakeLists.txt: with
// the project's flags, with -O0 and with -O3 -march=native, so the encoder's frames must come
// out bit for bit from differently optimised decoders (DESIGN.md rule 4).
// An .ibrac archive (the video coding) is decoded whole through codec::ArchiveDecoder, whose
// video decoder checks every frame's checksum: R_I's warp must come out the same in every build.
#include <cstdio>
#include <string>

#include "codec/archive.h"
#include "codec/archive_decoder.h"
#include "codec/raw_sequence.h"
#include "ibr/decoder.h"

namespace {

int DecodeArchive(const char* path) {
  auto reader = codec::ArchiveReader::Open(path);
  if (!reader.ok()) {
    std::fprintf(stderr, "decode_check: %s\n", reader.status().message().c_str());
    return 1;
  }
  codec::ArchiveDecoder decoder(**reader);
  size_t warped = 0;
  for (size_t k = 0; k < (*reader)->frameCount(); ++k) {
    auto frame = decoder.DecodeFrame(k);
    if (!frame.ok()) {
      std::fprintf(stderr, "decode_check: frame %zu: %s\n", k, frame.status().message().c_str());
      return 1;
    }
    warped += (*reader)->frame(k).video.warped;
  }
  std::printf("%zu frames, %zu warped: every final image matches the encoder's checksum\n",
              (*reader)->frameCount(), warped);
  return (*reader)->complete() && warped > 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: decode_check SEQUENCE.raw|ARCHIVE.ibrac\n");
    return 2;
  }
  const std::string path = argv[1];
  if (path.size() > 6 && path.substr(path.size() - 6) == ".ibrac") return DecodeArchive(argv[1]);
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
      decoder.AddIFrame(f.references.primary, f.iframe);
      continue;
    }
    auto decoded = decoder.DecodePredicted(f.references, f.camera, f.residual, f.checksum);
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
