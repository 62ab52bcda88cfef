// Remote rendering: `ibrac serve` keeps the volume and streams I-frames and residuals;
// `ibrac connect` holds only I-frames and decodes with R_I (docs/protocol.md).
#pragma once

#include <string>
#include <vector>

#include "app/remote_io.h"
#include "app/scene_setup.h"
#include "app/video_encode.h"

namespace app {

struct ServeOptions {
  SceneOptions scene;                    // scene.volume: volume 0
  std::vector<std::string> moreVolumes;  // volumes 1, 2, ... with the same scene options
  std::string listen = "127.0.0.1:0";    // port 0: any free port (printed)
  std::string tokenFile;
  int maxSessions = 8;
  int timeoutSeconds = 30;
  ServerTls tls;
  std::string coding = "paper";  // or video: AV1 with the warp (protocol 2 clients only)
  VideoOptions video;
};
int RunServe(const ServeOptions& options);

struct ConnectOptions {
  std::string address;
  std::string tokenFile;
  std::string path;  // camera path JSON, relative to the scene the server describes
  int frames = 24;   // without --path: an orbit of this many frames
  std::string out;
  int timeoutSeconds = 30;
  bool quiet = false;
  bool preview = false;      // also write the image shown at once (frame_NNNN_preview.png)
  bool interactive = false;  // poses from commands on standard input (orbit DEG, tilt DEG, zoom F)
  ClientTls tls;
  uint32_t volume = 0;      // which of the server's volumes
  double shapeMbps = 0;     // > 0: through an in-process link of this rate
  double shapeDelayMs = 0;  // and this one-way delay
};
int RunConnect(const ConnectOptions& options);

}  // namespace app
