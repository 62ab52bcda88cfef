// `ibrac simulate`: encode a camera path in memory, decode it without the volume, check the
// two agree bit for bit, and measure residual sparsity, PSNR and speed against full R_M renders.
#pragma once

#include <string>

#include "app/pipeline/scene_setup.h"

namespace app {

struct SimulateOptions {
  SceneOptions scene;
  std::string out;   // optional: frames and a Plate-1 contact sheet
  std::string json;  // optional: per-frame figures as JSON
  std::string dump;  // optional: the encoded sequence as a raw dump (codec/raw_sequence.h)
  // optional: write the archive as frames are encoded, then decode it from the file alone (the
  // client's path) and check every frame against the encoder's final image
  std::string archive;
  bool quiet = false;  // summary only
};

// Returns the exit code: 0 when every frame decoded bit-exactly, 1 otherwise (message printed).
int RunSimulate(const SimulateOptions& options);

}  // namespace app
