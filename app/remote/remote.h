// Remote rendering, the server: `ibrac serve` keeps the volume and streams I-frames and
// residuals (or the video coding's frames) to clients (docs/protocol.md). The client side is
// app/cli/connect_command.h, which reaches no part of the scene or the model renderer.
#pragma once

#include <string>
#include <vector>

#include "app/pipeline/scene_setup.h"
#include "app/pipeline/video_encode.h"
#include "app/remote/remote_io.h"
#include "pacs/dicomweb.h"

namespace app {

struct ServeOptions {
  SceneOptions scene;                    // scene.volume: volume 0 (may be empty with a PACS)
  std::vector<std::string> moreVolumes;  // volumes 1, 2, ... with the same scene options
  std::string listen = "127.0.0.1:0";    // port 0: any free port (printed)
  std::string tokenFile;
  int maxSessions = 8;
  int timeoutSeconds = 30;
  ServerTls tls;
  std::string coding = "paper";  // or video: AV1 with the warp (protocol 2 clients only)
  VideoOptions video;
  pacs::PacsOptions pacs;  // url not empty: the PACS's series too (protocol 3 clients)
  std::string pacsCache;   // default: $XDG_CACHE_HOME/ibrac/pacs or ~/.cache/ibrac/pacs
  uint64_t pacsCacheMb = 4096;
  int pacsLoaded = 4;  // series kept loaded in memory (the least recently used go)
  // Added to the niceness of every thread the server has and starts: its renders yield the cores
  // to interactive programs on the same machine (a viewer's preview, the GUI); 0 keeps it.
  int nice = 10;
};
int RunServe(const ServeOptions& options);

}  // namespace app
