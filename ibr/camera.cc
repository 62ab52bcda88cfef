#include "ibr/camera.h"

#include <cmath>
#include <numbers>
#include <string>

namespace ibr {
namespace {
bool Finite(Vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
}  // namespace

StatusOr<Camera> Camera::FromPose(const CameraPose& pose) {
  return FromPoseAndTangent(pose, std::tan(pose.fovYDegrees * (std::numbers::pi / 360.0)));
}

StatusOr<Camera> Camera::FromPoseAndTangent(const CameraPose& pose, double tanHalfFovY) {
  // Below kMinTanHalfFov a projection's division can overflow to infinity (found by
  // archive_fuzz: a denormal tangent made R_I's walk start at an infinite pixel).
  if (!std::isfinite(tanHalfFovY) || !(tanHalfFovY >= kMinTanHalfFov))
    return Status(StatusCode::kInvalidArgument, "camera field of view is not finite or too small");
  if (!Finite(pose.eye) || !Finite(pose.target) || !Finite(pose.up) ||
      !std::isfinite(pose.fovYDegrees))
    return Status(StatusCode::kInvalidArgument, "camera has a non-finite value");
  if (!(pose.fovYDegrees > 0.0 && pose.fovYDegrees < 180.0))
    return Status(StatusCode::kInvalidArgument,
                  "camera field of view must be in (0, 180) degrees, got " +
                      std::to_string(pose.fovYDegrees));
  if (pose.width < 1 || pose.height < 1 || pose.width > kMaxImageSide ||
      pose.height > kMaxImageSide)
    return Status(StatusCode::kInvalidArgument,
                  "image size " + std::to_string(pose.width) + "x" + std::to_string(pose.height) +
                      " is outside 1.." + std::to_string(kMaxImageSide));
  if (!(tanHalfFovY * static_cast<double>(pose.width) / pose.height >= kMinTanHalfFov))
    return Status(StatusCode::kInvalidArgument, "camera field of view is too small");
  Vec3 view = pose.target - pose.eye;
  double viewLength = Length(view);
  if (!(viewLength > 0)) return Status(StatusCode::kInvalidArgument, "camera eye equals target");
  Camera c;
  c.pose_ = pose;
  c.forward_ = (1.0 / viewLength) * view;
  Vec3 right = Cross(c.forward_, pose.up);
  double rightLength = Length(right);
  if (!(rightLength > 1e-9 * Length(pose.up)) || !(rightLength > 0))
    return Status(StatusCode::kInvalidArgument, "camera up is parallel to the view direction");
  c.right_ = (1.0 / rightLength) * right;
  c.up_ = Cross(c.right_, c.forward_);
  c.tanHalfFovY_ = tanHalfFovY;
  c.tanHalfFovX_ = c.tanHalfFovY_ * static_cast<double>(pose.width) / pose.height;
  return c;
}

StatusOr<Camera> Camera::FromExact(const CameraPose& pose, Vec3 forward, Vec3 right, Vec3 up,
                                   double tanHalfFovY, double tanHalfFovX) {
  auto bad = [](const char* m) { return Status(StatusCode::kCorrupt, m); };
  if (!Finite(pose.eye) || !Finite(pose.target) || !Finite(pose.up) || !Finite(forward) ||
      !Finite(right) || !Finite(up) || !std::isfinite(pose.fovYDegrees) ||
      !std::isfinite(tanHalfFovY) || !std::isfinite(tanHalfFovX))
    return bad("camera has a non-finite value");
  if (pose.width < 1 || pose.height < 1 || pose.width > kMaxImageSide ||
      pose.height > kMaxImageSide)
    return bad("camera image size out of range");
  if (!(tanHalfFovY >= kMinTanHalfFov) || !(tanHalfFovX >= kMinTanHalfFov))
    return bad("camera field of view is not positive or too small");
  for (Vec3 v : {forward, right, up})
    if (std::fabs(Dot(v, v) - 1.0) > 1e-9) return bad("camera basis is not unit length");
  if (std::fabs(Dot(forward, right)) > 1e-9 || std::fabs(Dot(forward, up)) > 1e-9 ||
      std::fabs(Dot(right, up)) > 1e-9)
    return bad("camera basis is not orthogonal");
  Camera c;
  c.pose_ = pose;
  c.forward_ = forward;
  c.right_ = right;
  c.up_ = up;
  c.tanHalfFovY_ = tanHalfFovY;
  c.tanHalfFovX_ = tanHalfFovX;
  return c;
}

}  // namespace ibr
