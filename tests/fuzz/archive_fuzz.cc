// Fuzz target: the archive reader and the archive decoder. Any input opens with an error or
// yields frames that decode or fail with an error: never a crash, a hang or a huge allocation.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "codec/archive.h"
#include "codec/archive_decoder.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string file = (std::filesystem::temp_directory_path() /
                      ("ibrac_archive_fuzz_" + std::to_string(getpid()) + ".ibrac"))
                         .string();
  {
    std::ofstream f(file, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  auto reader = codec::ArchiveReader::Open(file);
  if (reader.ok()) {
    codec::ArchiveDecoder decoder(**reader);
    for (size_t k = 0; k < (*reader)->frameCount() && k < 16; ++k) (void)decoder.DecodeFrame(k);
  }
  std::filesystem::remove(file);
  return 0;
}
