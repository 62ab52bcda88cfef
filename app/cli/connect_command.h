// Remote rendering, the client: `ibrac connect` holds only what the server sends and decodes
// with R_I (docs/protocol.md). Nothing here includes the scene or the model renderer.
#pragma once

#include <cstdint>
#include <string>

#include "app/remote/remote_io.h"

namespace app {

struct ConnectOptions {
  std::string address;
  std::string tokenFile;
  std::string path;  // camera path JSON, relative to the scene the server describes
  int frames = 24;   // without --path: an orbit of this many frames
  std::string out;
  int timeoutSeconds = 30;
  bool quiet = false;
  bool preview = false;      // also write the image shown at once (frame_NNNN_preview.png)
  int previewStep = 0;       // the preview's coarse pass: R_I on every Nth pixel; 0: PreviewStep
  bool interactive = false;  // poses from commands on standard input (orbit DEG, tilt DEG, zoom F)
  ClientTls tls;
  uint32_t volume = 0;      // which of the server's volumes
  std::string series;       // or a DICOM series (Series Instance UID) of the server's PACS
  bool list = false;        // print the studies the server offers and stop
  bool json = false;        // the list as JSON
  double shapeMbps = 0;     // > 0: through an in-process link of this rate
  double shapeDelayMs = 0;  // and this one-way delay
};
int RunConnect(const ConnectOptions& options);

}  // namespace app
