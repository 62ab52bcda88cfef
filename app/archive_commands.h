// `ibrac encode`, `ibrac info ARCHIVE` and `ibrac verify`: the archive commands of the server.
#pragma once

#include <string>

#include "app/scene_setup.h"

namespace app {

struct EncodeOptions {
  SceneOptions scene;
  std::string out;
  std::string residualCoder = "predicted-zstd";  // or raw-zlib (the paper's)
  bool quiet = false;
};

int RunEncode(const EncodeOptions& options);
// True when the file starts with the archive magic.
bool IsArchive(const std::string& path);
int RunArchiveInfo(const std::string& archive, bool json);
int RunVerify(const std::string& archive, const std::string& volume);

}  // namespace app
