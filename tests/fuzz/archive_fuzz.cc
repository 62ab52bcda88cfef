// Fuzz target: the archive reader and the archive decoder, from bytes in memory. Any input
// opens with an error or yields frames that decode or fail with an error: never a crash, a hang
// or a huge allocation.
#include <cstdint>
#include <span>

#include "codec/archive.h"
#include "codec/archive_decoder.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  auto reader = codec::ArchiveReader::FromBytes(std::span(data, size), "fuzz.ibrac");
  if (reader.ok()) {
    codec::ArchiveDecoder decoder(**reader);
    for (size_t k = 0; k < (*reader)->frameCount() && k < 16; ++k) (void)decoder.DecodeFrame(k);
  }
  return 0;
}
