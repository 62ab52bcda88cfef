// The pinhole camera shared by R_M and R_I: pose, derived orthonormal basis, rays and projection.
#pragma once

#include "ibr/status.h"
#include "ibr/vec.h"

namespace ibr {

// What a user specifies: position, look-at target, up, vertical field of view, image size.
struct CameraPose {
  Vec3 eye;
  Vec3 target;
  Vec3 up{0, 0, 1};
  double fovYDegrees = 30.0;
  int width = 512;
  int height = 512;
  bool operator==(const CameraPose&) const = default;
};

inline constexpr int kMaxImageSide = 16384;
// The smallest tangent of half a field of view a camera takes (about 1.1e-7 degrees).
inline constexpr double kMinTanHalfFov = 1e-9;

// A validated camera with its derived basis. Pixel (i, j) has its centre at continuous
// coordinates (i + 0.5, j + 0.5); row 0 is the top of the image.
//
// Every derived value is computed once, here, so a decoder that receives them as exact binary
// numbers (DESIGN.md rule 4) never recomputes the tangent of the field of view itself.
class Camera {
 public:
  // Fails (kInvalidArgument) when eye == target, up is parallel to the view direction, the field of
  // view is outside (0, 180) degrees, a value is not finite, or a side is outside [1, 16384].
  static StatusOr<Camera> FromPose(const CameraPose& pose);
  // The same with tan(fovY / 2) given: everything else (the basis, tan(fovX / 2)) is computed
  // from the pose with IEEE operations only (no library function), so a decoder that receives the
  // pose and the tangent exactly rebuilds the very same camera (codec's pose change).
  static StatusOr<Camera> FromPoseAndTangent(const CameraPose& pose, double tanHalfFovY);
  // Rebuilds a camera from exactly transmitted values (a decoder must not recompute the
  // tangent of the field of view: DESIGN.md rule 4). Fails kCorrupt when a value is not finite,
  // the basis is not orthonormal to 1e-9, a tangent is not positive or a side is out of range.
  static StatusOr<Camera> FromExact(const CameraPose& pose, Vec3 forward, Vec3 right, Vec3 up,
                                    double tanHalfFovY, double tanHalfFovX);

  const CameraPose& pose() const { return pose_; }
  int width() const { return pose_.width; }
  int height() const { return pose_.height; }
  Vec3 eye() const { return pose_.eye; }
  // Orthonormal basis: rows of cameraFromWorld's linear part.
  Vec3 forward() const { return forward_; }
  Vec3 right() const { return right_; }
  Vec3 up() const { return up_; }
  double tanHalfFovY() const { return tanHalfFovY_; }
  double tanHalfFovX() const { return tanHalfFovX_; }

  // World direction of the ray through continuous pixel coordinates (px, py). Its component along
  // forward() is exactly 1, so the ray eye + t * dir reaches camera depth t.
  Vec3 RayDirection(double px, double py) const {
    return forward_ + RayOffsetX(px) + RayOffsetY(py);
  }
  // RayDirection's two terms beside forward(), for a caller that sums them per column and row
  // (forward() + RayOffsetX(px) + RayOffsetY(py), in that order, is RayDirection bit for bit).
  Vec3 RayOffsetX(double px) const {
    return ((2.0 * px / pose_.width - 1.0) * tanHalfFovX_) * right_;
  }
  Vec3 RayOffsetY(double py) const {
    return ((1.0 - 2.0 * py / pose_.height) * tanHalfFovY_) * up_;
  }
  // Camera depth (distance along forward()) of a world point; negative behind the camera.
  double DepthOf(Vec3 worldPoint) const { return Dot(worldPoint - pose_.eye, forward_); }
  // Continuous pixel coordinates of a world point. Returns false (outputs untouched) when the
  // point is not strictly in front of the camera.
  bool Project(Vec3 worldPoint, double* px, double* py) const {
    const Vec3 v = worldPoint - pose_.eye;
    const double z = Dot(v, forward_);
    if (!(z > 0)) return false;
    const double ndcX = Dot(v, right_) / (z * tanHalfFovX_);
    const double ndcY = Dot(v, up_) / (z * tanHalfFovY_);
    *px = (ndcX + 1.0) * 0.5 * pose_.width;
    *py = (1.0 - ndcY) * 0.5 * pose_.height;
    return true;
  }

 private:
  CameraPose pose_;
  Vec3 forward_, right_, up_;
  double tanHalfFovY_ = 0, tanHalfFovX_ = 0;
};

}  // namespace ibr
