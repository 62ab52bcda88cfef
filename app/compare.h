// `ibrac compare`: ibrac at several settings against MPEG-1, H.264 and HEVC (libavcodec) on the
// same ground-truth frames, every byte counted, PSNR by our own code; the paper's Fig. 6 and
// Fig. 9 data; results as JSON and Markdown for scripts/results.sh to plot.
#pragma once

#include <string>
#include <vector>

#include "app/scene_setup.h"

namespace app {

struct CompareOptions {
  SceneOptions scene;
  std::string out;
  std::vector<int> x264Crf{16, 20, 24, 28, 34};
  std::vector<int> x265Crf{16, 20, 24, 28, 34};
  bool quiet = false;
};

int RunCompare(const CompareOptions& options);

}  // namespace app
