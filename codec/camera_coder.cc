#include "codec/camera_coder.h"

namespace codec {

namespace {
void Vec(ByteWriter* out, ibr::Vec3 v) {
  out->F64(v.x);
  out->F64(v.y);
  out->F64(v.z);
}
ibr::Vec3 Vec(ByteReader* in) {
  double x = in->F64(), y = in->F64(), z = in->F64();
  return {x, y, z};
}
}  // namespace

void WriteCamera(const ibr::Camera& c, ByteWriter* out) {
  const ibr::CameraPose& p = c.pose();
  Vec(out, p.eye);
  Vec(out, p.target);
  Vec(out, p.up);
  out->F64(p.fovYDegrees);
  out->U32(static_cast<uint32_t>(p.width));
  out->U32(static_cast<uint32_t>(p.height));
  Vec(out, c.forward());
  Vec(out, c.right());
  Vec(out, c.up());
  out->F64(c.tanHalfFovY());
  out->F64(c.tanHalfFovX());
}

ibr::StatusOr<ibr::Camera> ReadCamera(ByteReader* in) {
  ibr::CameraPose p;
  p.eye = Vec(in);
  p.target = Vec(in);
  p.up = Vec(in);
  p.fovYDegrees = in->F64();
  uint32_t w = in->U32(), h = in->U32();
  ibr::Vec3 f = Vec(in), r = Vec(in), u = Vec(in);
  double ty = in->F64(), tx = in->F64();
  if (!in->ok()) return in->status("camera");
  if (w > static_cast<uint32_t>(ibr::kMaxImageSide) ||
      h > static_cast<uint32_t>(ibr::kMaxImageSide))
    return ibr::Status(ibr::StatusCode::kCorrupt, "camera image size out of range");
  p.width = static_cast<int>(w);
  p.height = static_cast<int>(h);
  return ibr::Camera::FromExact(p, f, r, u, ty, tx);
}

}  // namespace codec
