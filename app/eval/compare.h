// `ibrac compare`: ibrac at several settings against MPEG-1, H.264 and HEVC (libavcodec) on the
// same ground-truth frames, every byte counted, PSNR by our own code; the paper's Fig. 6 and
// Fig. 9 data; results as JSON and Markdown for scripts/results.sh to plot.
#pragma once

#include <string>
#include <vector>

#include "app/pipeline/scene_setup.h"

namespace app {

struct CompareOptions {
  SceneOptions scene;
  std::string out;
  std::vector<int> x264Crf{4, 8, 12, 16, 20, 24, 28, 34};
  std::vector<int> x265Crf{4, 8, 12, 16, 20, 24, 28, 34};
  // Streaming H.264 (x264 preset medium, tune zerolatency: no B-frames, no look-ahead), what a
  // remote-rendering service would send instead of our I-frames and residuals.
  std::vector<int> x264ZerolatencyCrf{12, 16, 20, 24, 28};
  // RGB without conversion or chroma subsampling (x264 through libx264rgb, x265 in planar GBR):
  // the video codecs at their best fidelity, for the error-bounded comparison.
  std::vector<int> rgbCrf{0, 4, 8, 12, 16};
  // AV1: libaom good quality (cpu-used 4, its default look-ahead) in 4:2:0 and 4:4:4, and low
  // delay (no look-ahead, what a stream can use), SVT-AV1 (preset 8); CRF values.
  std::vector<int> av1Crf{16, 24, 32, 40, 48};
  std::vector<int> svtCrf{20, 28, 36, 44, 52};
  // JPEG-LS near-lossless (CharLS), every frame on its own: NEAR bounds each channel's error as
  // ibrac's --max-error does (the error-bounded mode's baseline).
  std::vector<int> jpeglsNear{0, 4, 8, 16};
  // ibrac's video coding (AV1 with R_I's warp as a reference) at these qualities: with its
  // defaults, with the low-delay coding (no look-ahead), and low-delay without the warp.
  std::vector<int> videoQuality{16, 24, 32, 40, 48};
  std::vector<std::string> codecs{
      "mpeg1",   "x264",    "x265",  "x264-zerolatency", "x264-rgb",     "x265-rgb", "av1",
      "av1-444", "svt-av1", "video", "video-lowdelay",   "video-nowarp", "jpeg-ls"};
  bool defaultSettingOnly = false;  // only the default ibrac setting
  bool errorBoundOnly = false;      // only ibrac's error-bounded settings (max error 0, 4, 8, 16)
  bool quiet = false;
};

int RunCompare(const CompareOptions& options);

// `ibrac sweep`: every knob that trades speed for accuracy or bits for quality, one at a time
// from the defaults: concavity threshold, I-frame spacing and threshold, hint against exact
// residual rendering, ray step, light, image size. Each point: bits per pixel, PSNR, encode and
// decode speed-ups against full rendering of the same frames. Writes sweep.json and sweep.md.
struct SweepOptions {
  SceneOptions scene;
  std::string out;
  std::vector<int> sizes{256, 512, 1024};
  bool quiet = true;
};
int RunSweep(const SweepOptions& options);

}  // namespace app
