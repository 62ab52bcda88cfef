#include "codec/camera_coder.h"

#include <array>
#include <bit>
#include <cstdint>

namespace codec {

namespace {
constexpr int kFields = 21;  // the doubles of a camera, in the order they are written
using Fields = std::array<double, kFields>;

void Put(Fields* f, int at, ibr::Vec3 v) { (*f)[at] = v.x, (*f)[at + 1] = v.y, (*f)[at + 2] = v.z; }
ibr::Vec3 Get(const Fields& f, int at) { return {f[at], f[at + 1], f[at + 2]}; }

Fields FieldsOf(const ibr::Camera& c) {
  Fields f{};
  const ibr::CameraPose& p = c.pose();
  Put(&f, 0, p.eye), Put(&f, 3, p.target), Put(&f, 6, p.up);
  f[9] = p.fovYDegrees;
  Put(&f, 10, c.forward()), Put(&f, 13, c.right()), Put(&f, 16, c.up());
  f[19] = c.tanHalfFovY(), f[20] = c.tanHalfFovX();
  return f;
}

ibr::StatusOr<ibr::Camera> CameraOf(const Fields& f, uint32_t w, uint32_t h) {
  if (w > static_cast<uint32_t>(ibr::kMaxImageSide) ||
      h > static_cast<uint32_t>(ibr::kMaxImageSide))
    return ibr::Status(ibr::StatusCode::kCorrupt, "camera image size out of range");
  ibr::CameraPose p;
  p.eye = Get(f, 0), p.target = Get(f, 3), p.up = Get(f, 6);
  p.fovYDegrees = f[9];
  p.width = static_cast<int>(w), p.height = static_cast<int>(h);
  return ibr::Camera::FromExact(p, Get(f, 10), Get(f, 13), Get(f, 16), f[19], f[20]);
}
// The pose change's fields: eye, target, up, fov (f[0..9]) and tan(fovY / 2) (f[19]).
constexpr int kPoseFields = 11;
constexpr int PoseField(int bit) { return bit < 10 ? bit : 19; }

ibr::StatusOr<ibr::Camera> CameraFromPose(const Fields& f, const ibr::Camera& previous) {
  ibr::CameraPose p = previous.pose();
  p.eye = Get(f, 0), p.target = Get(f, 3), p.up = Get(f, 6);
  p.fovYDegrees = f[9];
  auto c = ibr::Camera::FromPoseAndTangent(p, f[19]);
  if (!c.ok()) return ibr::Status(ibr::StatusCode::kCorrupt, c.status().message());
  return c;
}
}  // namespace

void WriteCamera(const ibr::Camera& c, ByteWriter* out) {
  const Fields f = FieldsOf(c);
  for (int i = 0; i < 10; ++i) out->F64(f[i]);
  out->U32(static_cast<uint32_t>(c.width()));
  out->U32(static_cast<uint32_t>(c.height()));
  for (int i = 10; i < kFields; ++i) out->F64(f[i]);
}

ibr::StatusOr<ibr::Camera> ReadCamera(ByteReader* in) {
  Fields f{};
  for (int i = 0; i < 10; ++i) f[i] = in->F64();
  const uint32_t w = in->U32(), h = in->U32();
  for (int i = 10; i < kFields; ++i) f[i] = in->F64();
  if (!in->ok()) return in->status("camera");
  return CameraOf(f, w, h);
}

void WriteCameraDelta(const ibr::Camera& c, const ibr::Camera& previous, ByteWriter* out) {
  const Fields f = FieldsOf(c), p = FieldsOf(previous);
  uint32_t mask = 0;
  for (int i = 0; i < kFields; ++i)
    if (std::bit_cast<uint64_t>(f[i]) != std::bit_cast<uint64_t>(p[i])) mask |= 1u << i;
  out->U32(mask);
  for (int i = 0; i < kFields; ++i)
    if (mask & (1u << i)) out->F64(f[i]);
}

ibr::StatusOr<ibr::Camera> ReadCameraDelta(ByteReader* in, const ibr::Camera& previous) {
  Fields f = FieldsOf(previous);
  const uint32_t mask = in->U32();
  if (!in->ok()) return in->status("camera change");
  if (mask >> kFields) return ibr::Status(ibr::StatusCode::kCorrupt, "camera change mask out of range");
  for (int i = 0; i < kFields; ++i)
    if (mask & (1u << i)) f[i] = in->F64();
  if (!in->ok()) return in->status("camera change");
  return CameraOf(f, static_cast<uint32_t>(previous.width()),
                  static_cast<uint32_t>(previous.height()));
}

namespace {
constexpr uint32_t kBinary32Bit = 1u << 15;      // the pose change's eye, target and up as f32
constexpr uint32_t kVectorBits = (1u << 9) - 1;  // eye, target, up: bits 0-8

bool IsBinary32(double v) {
  return std::bit_cast<uint64_t>(static_cast<double>(static_cast<float>(v))) ==
         std::bit_cast<uint64_t>(v);
}
}  // namespace

bool WritePoseChange(const ibr::Camera& c, const ibr::Camera& previous, ByteWriter* out) {
  const Fields f = FieldsOf(c), p = FieldsOf(previous);
  auto rebuilt = CameraFromPose(f, previous);
  if (!rebuilt.ok() || c.width() != previous.width() || c.height() != previous.height())
    return false;
  const Fields r = FieldsOf(*rebuilt);
  for (int i = 0; i < kFields; ++i)
    if (std::bit_cast<uint64_t>(r[i]) != std::bit_cast<uint64_t>(f[i])) return false;
  uint32_t mask = 0;
  bool binary32 = true;
  for (int bit = 0; bit < kPoseFields; ++bit)
    if (std::bit_cast<uint64_t>(f[PoseField(bit)]) != std::bit_cast<uint64_t>(p[PoseField(bit)])) {
      mask |= 1u << bit;
      if (bit < 9) binary32 = binary32 && IsBinary32(f[bit]);
    }
  if (binary32 && (mask & kVectorBits)) mask |= kBinary32Bit;
  out->U8(static_cast<uint8_t>(mask));
  out->U8(static_cast<uint8_t>(mask >> 8));
  for (int bit = 0; bit < kPoseFields; ++bit) {
    if (!(mask & (1u << bit))) continue;
    if (bit < 9 && (mask & kBinary32Bit))
      out->F32(static_cast<float>(f[bit]));
    else
      out->F64(f[PoseField(bit)]);
  }
  return true;
}

ibr::StatusOr<ibr::Camera> ReadPoseChange(ByteReader* in, const ibr::Camera& previous) {
  Fields f = FieldsOf(previous);
  const uint32_t mask = in->U8() | (static_cast<uint32_t>(in->U8()) << 8);
  if (!in->ok()) return in->status("camera pose change");
  const bool binary32 = mask & kBinary32Bit;
  if ((mask & ~kBinary32Bit) >> kPoseFields || (binary32 && !(mask & kVectorBits)))
    return ibr::Status(ibr::StatusCode::kCorrupt, "camera pose change mask out of range");
  for (int bit = 0; bit < kPoseFields; ++bit) {
    if (!(mask & (1u << bit))) continue;
    f[PoseField(bit)] = bit < 9 && binary32 ? static_cast<double>(in->F32()) : in->F64();
  }
  if (!in->ok()) return in->status("camera pose change");
  return CameraFromPose(f, previous);
}

ibr::CameraPose Binary32Pose(ibr::CameraPose p) {
  auto round = [](ibr::Vec3 v) {
    return ibr::Vec3{static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)};
  };
  p.eye = round(p.eye), p.target = round(p.target), p.up = round(p.up);
  return p;
}

}  // namespace codec
