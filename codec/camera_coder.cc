#include "codec/camera_coder.h"

#include <array>
#include <bit>
#include <cmath>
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

namespace {
// Mask bit 14 (with bit 15): each binary32 value travels as its difference from PredictedPose.
constexpr uint32_t kPredictedBit = 1u << 14;
using PosePrediction = std::array<float, 9>;

// The next of three points moving uniformly on a circle or a line: its steps d1 = x1 - x2 and
// d2 = x2 - x3 turn in the circle's plane by a fixed angle a, so the next step is
// 2 cos(a) d1 - d2 (exact in reals for any uniform circular motion in 3D, whatever its centre
// and axis; d1 itself on a line); cos(a) from the two steps. IEEE operations only.
ibr::Vec3 NextOnCircle(ibr::Vec3 x1, ibr::Vec3 x2, ibr::Vec3 x3) {
  const ibr::Vec3 d1 = x1 - x2, d2 = x2 - x3;
  const double cosine = ibr::Dot(d1, d2) / (ibr::Length(d1) * ibr::Length(d2));
  return std::isfinite(cosine) ? x1 + d1 * (2.0 * cosine) - d2 : x1 + d1;
}

// Where a camera that keeps moving as it did over `previous`, `earlier[0]` and `earlier[1]`
// (newest first) would be: eye, target and up each NextOnCircle, rounded to binary32; the same
// bits on both sides (a square root and a division are correctly rounded).
PosePrediction PredictedPose(const ibr::Camera& previous, const PoseHistory& earlier) {
  const ibr::CameraPose &p = previous.pose(), &b = earlier[0]->pose(), &c = earlier[1]->pose();
  const ibr::Vec3 vectors[3] = {NextOnCircle(p.eye, b.eye, c.eye),
                                NextOnCircle(p.target, b.target, c.target),
                                NextOnCircle(p.up, b.up, c.up)};
  PosePrediction out;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) out[3 * i + k] = static_cast<float>(vectors[i][k]);
  return out;
}

// A binary32 value as its distance from the prediction in units of the last place (the
// difference of the bit patterns modulo 2^32), zigzag and LEB128: 1 byte within 63 units.
void PutPredicted(float value, float predicted, ByteWriter* out) {
  const auto d =
      static_cast<int32_t>(std::bit_cast<uint32_t>(value) - std::bit_cast<uint32_t>(predicted));
  out->Varint((static_cast<uint32_t>(d) << 1) ^ static_cast<uint32_t>(d >> 31));
}
float GetPredicted(ByteReader* in, float predicted) {
  const uint32_t z = in->Varint();
  const uint32_t d = (z >> 1) ^ (0u - (z & 1u));
  return std::bit_cast<float>(std::bit_cast<uint32_t>(predicted) + d);
}

void WritePoseValues(const Fields& f, uint32_t mask, const PosePrediction* predicted,
                     ByteWriter* out) {
  out->U8(static_cast<uint8_t>(mask));
  out->U8(static_cast<uint8_t>(mask >> 8));
  for (int bit = 0; bit < kPoseFields; ++bit) {
    if (!(mask & (1u << bit))) continue;
    if (bit < 9 && predicted)
      PutPredicted(static_cast<float>(f[bit]), (*predicted)[bit], out);
    else if (bit < 9 && (mask & kBinary32Bit))
      out->F32(static_cast<float>(f[bit]));
    else
      out->F64(f[PoseField(bit)]);
  }
}
}  // namespace

bool WritePoseChange(const ibr::Camera& c, const ibr::Camera& previous, ByteWriter* out,
                     const PoseHistory& earlier) {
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
  ByteWriter plain;
  WritePoseValues(f, mask, nullptr, &plain);
  if (earlier[0] && earlier[1] && (mask & kBinary32Bit)) {  // the prediction where shorter
    const PosePrediction predicted = PredictedPose(previous, earlier);
    ByteWriter guessed;
    WritePoseValues(f, mask | kPredictedBit, &predicted, &guessed);
    if (guessed.bytes().size() < plain.bytes().size()) {
      out->Bytes(guessed.bytes());
      return true;
    }
  }
  out->Bytes(plain.bytes());
  return true;
}

ibr::StatusOr<ibr::Camera> ReadPoseChange(ByteReader* in, const ibr::Camera& previous,
                                          const PoseHistory& earlier) {
  Fields f = FieldsOf(previous);
  const uint32_t mask = in->U8() | (static_cast<uint32_t>(in->U8()) << 8);
  if (!in->ok()) return in->status("camera pose change");
  const bool binary32 = mask & kBinary32Bit, predicted = mask & kPredictedBit;
  if ((mask & ~(kBinary32Bit | kPredictedBit)) >> kPoseFields ||
      (binary32 && !(mask & kVectorBits)) || (predicted && !binary32))
    return ibr::Status(ibr::StatusCode::kCorrupt, "camera pose change mask out of range");
  if (predicted && !(earlier[0] && earlier[1]))
    return ibr::Status(ibr::StatusCode::kCorrupt,
                       "camera pose change predicted without the three frames before it");
  const PosePrediction guess = predicted ? PredictedPose(previous, earlier) : PosePrediction{};
  for (int bit = 0; bit < kPoseFields; ++bit) {
    if (!(mask & (1u << bit))) continue;
    f[PoseField(bit)] = bit >= 9    ? in->F64()
                        : predicted ? static_cast<double>(GetPredicted(in, guess[bit]))
                        : binary32  ? static_cast<double>(in->F32())
                                    : in->F64();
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
