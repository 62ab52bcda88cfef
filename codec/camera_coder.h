// Exact binary coding of a camera: the pose and every derived value, so a decoder rebuilds
// the very same rays without recomputing a transcendental function (DESIGN.md rule 4).
#pragma once

#include <array>

#include "codec/byte_io.h"
#include "ibr/camera.h"

namespace codec {
// 176 bytes: eye, target, up (9 doubles), fov, width, height, forward, right, up basis (9),
// tan(fovY/2), tan(fovX/2).
inline constexpr size_t kCameraBytes = 8 * 9 + 8 + 4 + 4 + 8 * 9 + 8 + 8;
void WriteCamera(const ibr::Camera& camera, ByteWriter* out);
// Fails kNeedMoreBytes when the data ends early, kCorrupt when Camera::FromExact refuses it.
ibr::StatusOr<ibr::Camera> ReadCamera(ByteReader* in);

// The same camera as a change from `previous` (of the same image size), still exact: a u32
// mask of the 21 doubles above (in that order, bit 0 eye.x) whose bits differ, then each of
// them (f64). 4 bytes for a still camera, 28 for a zoom that moves only the eye.
void WriteCameraDelta(const ibr::Camera& camera, const ibr::Camera& previous, ByteWriter* out);
ibr::StatusOr<ibr::Camera> ReadCameraDelta(ByteReader* in, const ibr::Camera& previous);

// Smaller still, for a camera whose basis and tan(fovX / 2) follow from its pose and tan(fovY / 2)
// by ibr::Camera::FromPoseAndTangent (every camera FromPose built): a u16 mask of the 11 doubles
// eye, target, up, fov, tan(fovY / 2) that differ from `previous`, then each (f64); the decoder
// rebuilds the rest with IEEE operations only. 18 bytes for an orbit step in a plane. Writes
// nothing and returns false when the rebuilt camera would not equal `camera` bit for bit.
// When every changed eye, target and up double is a binary32 value, mask bit 15 is set and they
// travel in 4 bytes each (fov and tan(fovY / 2) stay f64): 10 bytes for an orbit step in a plane.
// Given the two cameras before `previous` (newest first; VIDC frame layout 2), binary32 values
// may travel as their differences from a prediction of uniform motion on a circle or a line
// (mask bit 14: zigzag LEB128 of the difference of the bit patterns; written where shorter):
// 4 bytes for an orbit step, elevated or not, instead of 10.
using PoseHistory = std::array<const ibr::Camera*, 2>;
bool WritePoseChange(const ibr::Camera& camera, const ibr::Camera& previous, ByteWriter* out,
                     const PoseHistory& earlier = {});
ibr::StatusOr<ibr::Camera> ReadPoseChange(ByteReader* in, const ibr::Camera& previous,
                                          const PoseHistory& earlier = {});

// `pose` with its eye, target and up rounded to binary32 (to nearest; about 3e-5 mm at 500 mm), so
// that the pose changes of Camera::FromPose of it travel in binary32. A video archive's export
// renders a path's poses so (app/pipeline/video_encode.cc), and `ibrac connect` sends them so in
// a video-coded session (a streamed path equals its archive); a live stream carries the GUI's
// poses as they are (the GUI matches frames to its poses).
ibr::CameraPose Binary32Pose(ibr::CameraPose pose);
}  // namespace codec
