// Encoding the scene's path into an archive of the paper's coding (ibr::PathEncoder: frames in
// encoding order): what `ibrac encode` and the GUI's export share, so the same path and
// settings give the same bytes.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "app/pipeline/scene_setup.h"
#include "codec/residual_coder.h"
#include "ibr/path_encoder.h"

namespace app {

// The archive is written to OUT.partial and renamed when finished. `observer` sees each frame
// after it is written and returns false to stop: the archive is then finished with the frames
// written so far (a valid shorter archive; none at all when no frame was written). `path`, when
// given, is encoded instead of the scene's (the GUI's export of another path).
struct EncodeProgress {
  size_t index;        // the frame's position in the path
  size_t done, count;  // frames written so far (this one included), frames in the path
  uint64_t bytes;      // of this frame's chunks
  double ms;           // to encode and write it
};
using FrameObserver = std::function<bool(const EncodeProgress&, const ibr::EncodedFrame&)>;
struct EncodeSummary {
  size_t frames = 0, predicted = 0;
  uint64_t bytes = 0, residualBytes = 0, residualPixels = 0;
  double encodeMs = 0;
  bool cancelled = false;
};
ibr::StatusOr<EncodeSummary> EncodeArchive(
    Scene& scene, const SceneOptions& options, const std::string& out,
    codec::ResidualCoder coder = codec::kDefaultResidualCoder, const FrameObserver& observer = {},
    const ibr::CameraPath* path = nullptr);
// The cameras of a path, all of one size (and at least one).
ibr::StatusOr<std::vector<ibr::Camera>> PathCameras(const ibr::CameraPath& path);
// "3" or "3+4": a predicted frame's references as the commands print them.
std::string ReferenceNames(const ibr::References& references);

}  // namespace app
