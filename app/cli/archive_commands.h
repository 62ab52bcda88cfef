// `ibrac encode`, `ibrac info ARCHIVE` and `ibrac verify`: the archive commands of the server.
#pragma once

#include <string>

#include "app/pipeline/archive_encode.h"
#include "app/pipeline/video_encode.h"

namespace app {

struct EncodeOptions {
  SceneOptions scene;
  std::string out;
  std::string residualCoder = "predicted-zstd";  // codec::kResidualCoders names them
  std::string coding = "paper";                  // or video (AV1 with the warp, format v2)
  VideoOptions video;
  bool quiet = false;
};

int RunEncode(const EncodeOptions& options);

// `ibrac encode --coding video`: the per-frame table and the summary line.
int RunVideoEncode(const SceneOptions& scene, const VideoOptions& video, const std::string& out,
                   bool quiet);
int RunArchiveInfo(const std::string& archive, bool json);
int RunVerify(const std::string& archive, const std::string& volume);

}  // namespace app
