// Camera paths: explicit frames or generators (orbit, zoom, keyframes) relative to scene bounds.
#pragma once

#include <string>
#include <vector>

#include "ibr/camera.h"
#include "ibr/status.h"
#include "ibr/vec.h"

namespace ibr {

struct CameraPath {
  std::vector<CameraPose> poses;
};

// Orbit about an axis through the scene centre. Distance is a multiple of the bounding radius.
struct OrbitParams {
  int frames = 60;
  double degrees = 360.0;
  Vec3 axis{0, 0, 1};  // LPS: +z is superior
  double elevationDegrees = 15.0;
  double distance = 3.0;
  double fovYDegrees = 30.0;
};

// Straight dolly towards the centre from `start` to `end` radii along `direction` (centre to eye).
struct ZoomParams {
  int frames = 60;
  double start = 4.0;
  double end = 1.5;
  Vec3 direction{0, -1, 0};  // LPS: -y is anterior, so the default looks at the face
  Vec3 up{0, 0, 1};
  double fovYDegrees = 30.0;
};

// Fly-through: eyes and targets given relative to the centre in units of the bounding radius,
// interpolated by a Catmull-Rom spline (targets and ups linearly) over `frames` frames.
struct KeyframeParams {
  struct Key {
    Vec3 eye;
    Vec3 target{0, 0, 0};
    Vec3 up{0, 0, 1};
  };
  int frames = 60;
  std::vector<Key> keys;
  double fovYDegrees = 30.0;
};

inline constexpr int kMaxPathFrames = 1000000;

// Generators fail (kInvalidArgument) on a frame count outside [1, kMaxPathFrames], an empty or
// non-finite box, a zero axis, or fewer than two keys.
StatusOr<CameraPath> GenerateOrbit(const OrbitParams& p, const Box3& bounds, int width, int height);
StatusOr<CameraPath> GenerateZoom(const ZoomParams& p, const Box3& bounds, int width, int height);
StatusOr<CameraPath> GenerateKeyframes(const KeyframeParams& p, const Box3& bounds, int width,
                                       int height);

// Parses a path file (schema in docs/camera-path.md). Generators resolve against `bounds`.
// `width`/`height` > 0 override the file's size. Every pose is validated as a Camera.
StatusOr<CameraPath> ParseCameraPath(const std::string& json, const Box3& bounds, int width,
                                     int height);
StatusOr<CameraPath> LoadCameraPath(const std::string& file, const Box3& bounds, int width,
                                    int height);
// Explicit-frame JSON, exact round trip of every double (17 significant digits).
std::string CameraPathToJson(const CameraPath& path);

}  // namespace ibr
