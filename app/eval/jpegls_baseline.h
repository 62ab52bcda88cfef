// The error-bounded baseline: every frame coded on its own by JPEG-LS near-lossless (CharLS),
// whose NEAR parameter bounds every channel's error as ibrac's --max-error does.
#pragma once

#include <vector>

#include "app/eval/video_baseline.h"

namespace app {

// `nearLossless` 0: lossless. Fails with CharLS's message as one line.
ibr::StatusOr<VideoCodecRun> RunJpegLs(const std::vector<ibr::Frame>& frames, int nearLossless,
                                       int* maxError);

}  // namespace app
