// Fuzz target: the camera-path parser. Any input gives a path of valid cameras or an error.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "ibr/camera_path.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  ibr::Box3 bounds;
  bounds.Extend({-90, -100, -70});
  bounds.Extend({90, 120, 110});
  auto path =
      ibr::ParseCameraPath(std::string(reinterpret_cast<const char*>(data), size), bounds, 0, 0);
  if (path.ok()) {
    if (path->poses.size() > 100000) return 0;  // a legal large generator: not re-checked
    for (const auto& pose : path->poses)
      if (!ibr::Camera::FromPose(pose).ok()) std::abort();  // parser let a bad camera through
  }
  return 0;
}
