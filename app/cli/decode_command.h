// `ibrac decode` / `ibrac-decode`: an archive to PNG frames with R_I alone (no volume, no
// model renderer, no VTK, ITK or Qt: this is what a low-end client runs).
#pragma once

#include <string>

namespace app {

struct DecodeOptions {
  std::string archive;
  std::string out;
  bool quiet = false;
};

// 0: every frame decoded; 1: the archive is damaged or a frame failed (the frames before the
// damage are still written, and the message says where).
int RunDecode(const DecodeOptions& options);

// Decoder-only command line: `ibrac-decode IN.ibrac --out DIR [--threads N]`.
int RunDecodeMain(int argc, char** argv);

}  // namespace app
