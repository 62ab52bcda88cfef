// `ibrac simulate`: encode a camera path in memory, decode it without the volume, check the
// two agree bit for bit, and measure residual sparsity, PSNR and speed against full R_M renders.
#pragma once

#include <string>

namespace app {

struct SimulateOptions {
  std::string volume;
  std::string series;
  std::string path;         // camera path JSON; empty: a default orbit of `frames`
  std::string generator = "orbit";  // orbit or zoom, when path is empty
  int frames = 60;
  std::string size = "512x512";
  std::string tf = "mr-skin";
  double step = 0;          // R_M sample distance, mm (0: half the smallest spacing)
  std::string light = "scene";
  double threshold = 0;     // concavity threshold, mm (0: one voxel, the smallest spacing)
  int iframeEvery = 6;
  double iframeThreshold = 0.25;
  double hintMargin = -1;   // < 0: exact residual rendering
  std::string out;          // optional: frames and a Plate-1 contact sheet
  std::string json;         // optional: per-frame figures as JSON
  std::string dump;         // optional: the encoded sequence as a raw dump (codec/raw_sequence.h)
  bool quiet = false;       // summary only
};

// Returns the exit code: 0 when every frame decoded bit-exactly, 1 otherwise (message printed).
int RunSimulate(const SimulateOptions& options);

}  // namespace app
