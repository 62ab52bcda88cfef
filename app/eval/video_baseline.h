// The video codecs we measure ourselves against, through libavcodec: encode RGB frames (as
// YUV 4:2:0), decode them back, count every byte, PSNR in RGB against the frames given.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "ibr/frame.h"
#include "ibr/status.h"

namespace app {

struct VideoCodecRun {
  std::string label;   // e.g. "x264 veryslow crf 23"
  uint64_t bytes = 0;  // every packet plus the codec's extradata
  double encodeMs = 0;
  std::vector<double> psnr;  // per decoded frame, RGB, against the input frames
  int maxError = 0;          // the largest difference of a channel over every decoded frame
  size_t decodedFrames = 0;
};

// `encoder`: mpeg1video, libx264 or libx265; `options`: private options (preset, crf, ...).
// Fails with the libav error as one line.
ibr::StatusOr<VideoCodecRun> RunVideoCodec(const std::vector<ibr::Frame>& frames,
                                           const std::string& encoder,
                                           const std::map<std::string, std::string>& options,
                                           const std::string& label);

}  // namespace app
