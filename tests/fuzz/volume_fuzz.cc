// Fuzz target: the volume loaders. The first byte picks the format, the rest is the file. Any
// input loads (with a consistent geometry) or gives an error: never a crash or a hang.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "volume/volume_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* kExt[] = {".nrrd", ".mha", ".nii", ".nii.gz", ".vti", ".nhdr"};
  const char* ext = kExt[data[0] % 6];
  std::string file = (std::filesystem::temp_directory_path() /
                      ("ibrac_volume_fuzz_" + std::to_string(getpid()) + ext))
                         .string();
  {
    std::ofstream f(file, std::ios::binary);
    f.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  vol::LoadOptions options;
  options.maxBytes = 64 << 20;  // keep the fuzzer's memory small
  auto v = vol::LoadVolume(file, options);
  if (v.ok() && v->ByteSize() > options.maxBytes) std::abort();
  std::filesystem::remove(file);
  return 0;
}
