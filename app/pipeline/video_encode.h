// The video coding of the scene's path (`ibrac encode --coding video`): the sequence coded by AV1
// with R_I's warp as an extra reference (codec/warp_video.h), into an archive of format version 2,
// with PSNR against R_M per frame.
#pragma once

#include <functional>
#include <limits>
#include <string>

#include "app/pipeline/scene_setup.h"
#include "codec/warp_video.h"

namespace app {

struct VideoOptions {
  // AV1 constant-quality level, 0 (best) .. 63; -1: kDefaultQuality, or with an error bound E
  // ErrorBoundQuality(E).
  int quality = -1;
  int speed = -1;  // libaom cpu-used; -1: kDefaultSpeed, or kExactSpeed with --max-error 0
  // A frame's depth every this many frames; -1: 60 with the likely warp rules, 6 with the exact
  // ones (each measured best with its rules: docs/benchmarks.md, warp_structure).
  int anchorEvery = -1;
  std::string layout = "ycocg-r10";  // measured best: docs/evaluation.md
  bool warp = true;
  double warpMinDegrees = 6.0;  // the warp only while the camera moves this much a frame
  bool predictedReferences = true;
  // AV1 quantizer of the anchors' depth; -1: min(63, quality + 8) with the likely warp rules,
  // quality + 24 with the exact ones (docs/benchmarks.md, warp_structure).
  int depthQuality = -1;
  bool losslessDepth = false;  // the anchors' depth as lossless planes (the ablation)
  // The warp's rules: "likely" (default) makes R_I's best guess where it cannot be certain (no
  // silhouette guard, a wider connectivity threshold, background from the decoded colour);
  // "exact", R_I's certain decisions only, as every archive before 2026-12-17 (the ablation).
  std::string warpRules = "likely";
  // Archive export: libaom's look-ahead coding (this many frames) instead of the low-delay
  // coding with the warp. -1 (auto): kLookahead frames when no frame of the path would take
  // the warp (it moves less than warpMinDegrees everywhere, or no warp), else 0.
  int lookahead = -1;
  // Rate control: above 0, the colour's quantizer follows this many kilobits a second at `fps`
  // frames a second (the low-delay coding; --quality is where it starts).
  double bitrateKbps = 0;
  double fps = 30;
  // The codec's source picture: "render" (R_M's full render of every frame) or "final-image"
  // (the paper's final image: extracted pixels and R_M's residual rays; the low-delay coding).
  std::string source = "render";
};
inline constexpr int kLookahead = 35;  // libaom's default in good-quality mode
inline constexpr int kDefaultQuality = 32;
// libaom's cpu-used by default, and under an exact bound, where AV1 carries a thousandth of the
// bytes beneath the layer's intra images: 1.5x faster encoding for 0.03 % more bytes
// (docs/evaluation.md).
inline constexpr int kDefaultSpeed = 4, kExactSpeed = 8;
// The AV1 level of the error-bounded video coding for a bound E: 2E + 2 up to E 4, then
// 10 log2(E) - 10 (E 1: 4, 2: 6, 4: 10, 8: 20, 16: 30), the cheapest AV1 + correction measured
// on ch2 and inia19 or within 2 % of it; E 0: 63, the coarsest, under the layer's intra images
// (docs/evaluation.md).
int ErrorBoundQuality(int maxError);
// The defaults of anchorEvery and depthQuality (as quality + delta), likely and exact rules.
inline constexpr int kLikelyAnchorEvery = 60, kLikelyDepthDelta = 8;
inline constexpr int kExactAnchorEvery = 6, kExactDepthDelta = 24;
// A scene header turned into the video coding's: the options' references, depth and warp rules.
void SetVideoCoding(const VideoOptions& video, codec::ArchiveHeader* header);

struct VideoSummary {
  size_t frames = 0, warped = 0, anchors = 0;
  uint64_t bytes = 0, depthBytes = 0, possibleHits = 0;
  double psnrSum = 0, psnrMin = std::numeric_limits<double>::infinity(), renderMs = 0, warpMs = 0,
         codeMs = 0;
  bool cancelled = false;
};
// Sees each frame after it is written (index, count, frame, PSNR vs R_M); false stops.
using VideoObserver = std::function<bool(size_t, size_t, const codec::EncodedVideoFrame&, double)>;

// The codec's settings from the options (fails on a bad layout or range); `layout` receives the
// layout, which the stream's header carries.
// `maxError` >= 0: the error-bounded mode (the scene's --max-error).
ibr::StatusOr<codec::VideoSettings> VideoSettingsFrom(const VideoOptions& video,
                                                      codec::Av1Layout* layout, int maxError = -1);
// The settings for one scene: a final-image source predicts under the scene's encoder settings
// (its rules, reference policy and depth quantum).
codec::VideoSettings ForScene(codec::VideoSettings settings, const Scene& scene);

// The look-ahead EncodeVideoArchive uses on `path` (0: the low-delay coding with the warp).
int LookaheadFor(const VideoOptions& video, const ibr::CameraPath& path);

// The scene's path, or `path` when given (the GUI's export), which `options` must then name.
ibr::StatusOr<VideoSummary> EncodeVideoArchive(Scene& scene, const SceneOptions& options,
                                               const VideoOptions& video, const std::string& out,
                                               const VideoObserver& observer = {},
                                               const ibr::CameraPath* path = nullptr);
}  // namespace app
