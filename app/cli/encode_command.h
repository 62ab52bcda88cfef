// `ibrac encode`: a camera path into an archive, the paper's coding (format v1) or the video
// coding (format v2).
#pragma once

#include <string>

#include "app/pipeline/scene_setup.h"
#include "app/pipeline/video_encode.h"
#include "codec/residual_coder.h"

namespace app {

struct EncodeOptions {
  SceneOptions scene;
  std::string out;
  std::string residualCoder = codec::ResidualCoderName(codec::kDefaultResidualCoder);
  // paper, video (AV1 with the warp, format v2), or empty: paper, video with --max-error above 0
  // (the error-bounded video coding needs 51-87 % fewer bits: docs/evaluation.md).
  std::string coding;
  VideoOptions video;
  bool quiet = false;
};

// The command's exit code: 0, or 1 after the one error line.
int RunEncode(const EncodeOptions& options);

}  // namespace app
