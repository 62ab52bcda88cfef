// The video coding's rows of `ibrac compare`: ibrac --coding video at a quality (default,
// low delay, without the warp), encoded into an archive, decoded from the file alone and checked
// bit for bit.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/pipeline/scene_setup.h"
#include "app/pipeline/video_encode.h"

namespace app {

ibr::StatusOr<nlohmann::json> RunVideoSetting(Scene& scene, const SceneOptions& sceneOptions,
                                              const std::vector<ibr::Frame>& truth,
                                              double fullTotalMs, const VideoOptions& video,
                                              const std::string& label, const std::string& outDir,
                                              bool quiet);

// The rows of RunVideoSetting at each quality added to `methods`, family "ibrac-" + variant:
// "video" (the defaults: look-ahead chosen by the path), "video-lowdelay" (no look-ahead, the
// warp where the camera moves fast), "video-nowarp" (no look-ahead, no warp: the ablation),
// "video-exact" (the warp's exact rules), "video-final-image" (low delay, the paper's final
// image as the codec's source instead of R_M's full render), "video-stream" (what `ibrac serve
// --coding video` sends: low delay, the warp however slowly the camera moves).
ibr::Status AddVideoRows(Scene& scene, const SceneOptions& sceneOptions,
                         const std::vector<ibr::Frame>& truth, double fullTotalMs,
                         const std::vector<int>& qualities, const std::string& variant,
                         const std::string& outDir, bool quiet, nlohmann::json* methods);

// The error-bounded video coding (`--coding video --max-error E`) at each bound as rows, family
// "ibrac-video-error-bound": every decoded frame checked within E of the full render.
ibr::Status AddErrorBoundVideoRows(Scene& scene, const SceneOptions& sceneOptions,
                                   const std::vector<ibr::Frame>& truth, double fullTotalMs,
                                   const std::vector<int>& bounds, const std::string& outDir,
                                   bool quiet, nlohmann::json* methods);

}  // namespace app
