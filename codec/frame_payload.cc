#include "codec/frame_payload.h"

#include <cmath>
#include <string>

#include "codec/byte_io.h"
#include "codec/camera_coder.h"
#include "codec/plane_coder.h"
#include "ibr/checksum.h"

namespace codec {

using ibr::Status;
using ibr::StatusCode;

namespace {
// The front plane as the depth coder takes it: how far in front of the depth each pixel's
// front lies (a multiple of the quantum, >= 0; background stays background).
ibr::Frame FrontGapFrame(const ibr::Frame& f) {
  ibr::Frame gap(f.camera);
  for (size_t i = 0; i < f.PixelCount(); ++i)
    gap.depth[i] = std::isfinite(f.depth[i]) ? f.depth[i] - f.front[i] : ibr::kBackgroundDepth;
  return gap;
}
}  // namespace

namespace {
// A depth-like plane (depth, or the front's gap) with the wanted coder, JPEG XL falling back to
// zstd where the quanta do not fit; writes the coder byte, the length and the bytes.
void WriteDepthLikePlane(const ibr::Frame& f, double quantum, PlaneCoding coding, ByteWriter* p) {
  if (coding == PlaneCoding::kJpegXl && !DepthFitsJxl(f, quantum)) coding = PlaneCoding::kZstd;
  const std::vector<uint8_t> bytes =
      coding == PlaneCoding::kJpegXl ? EncodeDepthPlaneJxl(f, quantum)
                                     : EncodeDepthPlane(f, quantum, static_cast<Entropy>(coding));
  p->U8(static_cast<uint8_t>(coding));
  p->U32(static_cast<uint32_t>(bytes.size()));
  p->Bytes(bytes);
}
}  // namespace

std::vector<uint8_t> EncodeIFramePayload(uint32_t frameIndex, uint32_t id, const ibr::Frame& f,
                                         uint32_t checksum, int colorStep, PlaneCoding coding,
                                         double depthQuantum) {
  ByteWriter p;
  p.U32(frameIndex);
  p.U32(id);
  WriteCamera(f.camera, &p);
  p.U32(checksum);
  const bool jxl = coding == PlaneCoding::kJpegXl;
  const Entropy entropy = jxl ? Entropy::kZstd : static_cast<Entropy>(coding);
  std::vector<uint8_t> color =
      jxl ? EncodeColorPlaneJxl(f, colorStep) : EncodeColorPlane(f, entropy, colorStep);
  p.U8(static_cast<uint8_t>(coding));
  p.U8(static_cast<uint8_t>(colorStep));
  p.U32(static_cast<uint32_t>(color.size()));
  p.Bytes(color);
  WriteDepthLikePlane(f, depthQuantum, coding, &p);
  if (!f.objectId.empty()) {  // a scene with surfaces: the object ids
    std::vector<uint8_t> ids = EncodeObjectIdPlane(f, entropy);
    p.U8(static_cast<uint8_t>(entropy));
    p.U32(static_cast<uint32_t>(ids.size()));
    p.Bytes(ids);
  }
  if (!f.front.empty())  // the front plane, as its gap in front of the depth
    WriteDepthLikePlane(FrontGapFrame(f), depthQuantum, coding, &p);
  return std::move(p.bytes());
}

std::vector<uint8_t> EncodePredictedPayload(uint32_t frameIndex, const ibr::References& refs,
                                            const ibr::Frame& final,
                                            std::span<const uint32_t> order,
                                            std::span<const uint8_t> samples, uint32_t checksum,
                                            ResidualCoder coder) {
  ByteWriter p;
  p.U32(frameIndex);
  p.U32(refs.primary);
  WriteCamera(final.camera, &p);
  p.U32(checksum);
  std::vector<uint8_t> coded = EncodeResidual(final, order, samples, coder);
  p.U8(static_cast<uint8_t>(coder));
  p.U32(static_cast<uint32_t>(order.size()));
  p.U32(static_cast<uint32_t>(coded.size()));
  p.Bytes(coded);
  if (refs.second) p.U32(*refs.second);
  return std::move(p.bytes());
}

ibr::StatusOr<StoredFrame> ParseFramePayload(bool iframe, std::span<const uint8_t> payload,
                                             int width, int height, bool objectIds) {
  ByteReader p(payload);
  StoredFrame f;
  f.type = iframe ? ChunkFrameType::kIFrame : ChunkFrameType::kPredicted;
  f.frameIndex = p.U32();
  f.id = p.U32();
  auto cam = ReadCamera(&p);
  if (!cam.ok()) return cam.status();
  f.camera = *cam;
  if (f.camera.width() != width || f.camera.height() != height)
    return Status(StatusCode::kCorrupt, "frame size differs from the header's");
  f.checksum = p.U32();
  const uint8_t* data;
  bool ok = true;
  if (iframe) {
    uint8_t ce = p.U8();
    f.colorStep = p.U8();
    uint32_t cl = p.U32();
    ok = p.Take(cl, &data);
    if (ok) f.color.assign(data, data + cl);
    uint8_t de = p.U8();
    uint32_t dl = p.U32();
    ok = ok && p.Take(dl, &data);
    if (ok) f.depth.assign(data, data + dl);
    uint8_t ie = 2;
    if (ok && objectIds) {  // the id plane, in every I-frame of a scene with surfaces
      ie = p.U8();
      uint32_t il = p.U32();
      ok = p.Take(il, &data) && il > 0;
      if (ok) f.ids.assign(data, data + il);
    }
    uint8_t fe = 2;
    if (ok && p.ok() && p.remaining() > 0) {  // the optional front plane
      fe = p.U8();
      uint32_t fl = p.U32();
      ok = p.Take(fl, &data) && fl > 0;
      if (ok) f.front.assign(data, data + fl);
    }
    const bool idKnown = ie == 1 || ie == 2;  // ids have no JPEG XL coder
    if (!IsPlaneCoding(ce) || !IsPlaneCoding(de) || !IsPlaneCoding(fe) || !idKnown ||
        f.colorStep < 1 || f.colorStep > kMaxColorStep)
      return Status(StatusCode::kCorrupt, "unknown plane coder");
    f.colorCoding = static_cast<PlaneCoding>(ce);
    f.depthCoding = static_cast<PlaneCoding>(de);
    f.frontCoding = static_cast<PlaneCoding>(fe);
    f.idCoding = static_cast<PlaneCoding>(ie);
  } else {
    uint8_t coder = p.U8();
    f.residualPixels = p.U32();
    uint32_t len = p.U32();
    ok = p.Take(len, &data);
    if (ok) f.residual.assign(data, data + len);
    if (ok && p.ok() && p.remaining() > 0) f.secondId = p.U32();  // the optional second reference
    const std::optional<ResidualCoder> known = ResidualCoderFromId(coder);
    if (!known) return Status(StatusCode::kCorrupt, "unknown residual coder");
    if (f.secondId == f.id)
      return Status(StatusCode::kCorrupt, "a predicted frame names one reference twice");
    if (f.residualPixels > static_cast<uint64_t>(width) * height)
      return Status(StatusCode::kCorrupt, "residual count larger than the image");
    f.residualCoder = *known;
  }
  if (!ok || !p.ok() || p.remaining() != 0)
    return Status(StatusCode::kCorrupt,
                  std::string(iframe ? "IFRM" : "PFRM") + " payload lengths disagree");
  return f;
}

ibr::StatusOr<StoredFrame> ParseVideoFramePayload(std::span<const uint8_t> payload, int width,
                                                  int height, const VideoPayloadContext& context) {
  auto parsed = ParseVideoPayload(payload, width, height, context);
  if (!parsed.ok()) return parsed.status();
  StoredFrame f;
  f.type = ChunkFrameType::kVideo;
  f.frameIndex = f.id = parsed->frameIndex;
  f.camera = parsed->camera;
  f.checksum = parsed->checksum;
  f.video = std::move(parsed).value();
  return f;
}

std::vector<uint8_t> EncodeBoundedVideoPayload(std::span<const uint8_t> vfrm, uint32_t frameIndex,
                                               const Correction& correction) {
  ByteWriter w;
  w.Varint(static_cast<uint32_t>(vfrm.size()));
  w.Bytes(vfrm);
  w.Bytes(EncodeCorrectionPayload(frameIndex, correction));
  return std::move(w.bytes());
}

ibr::StatusOr<StoredFrame> ParseBoundedVideoFramePayload(std::span<const uint8_t> payload,
                                                         int width, int height,
                                                         const VideoPayloadContext& context) {
  ByteReader r(payload);
  const uint32_t n = r.Varint();
  const uint8_t* vfrm = nullptr;
  if (!r.ok() || !r.Take(n, &vfrm)) return Status(StatusCode::kCorrupt, "VCOR length out of range");
  auto f = ParseVideoFramePayload({vfrm, n}, width, height, context);
  if (!f.ok()) return f.status();
  const size_t at = payload.size() - r.remaining();
  auto c = ParseCorrectionPayload(payload.subspan(at), static_cast<uint64_t>(width) * height);
  if (!c.ok()) return c.status();
  if (c->frameIndex != f->frameIndex)
    return Status(StatusCode::kCorrupt, "VCOR correction of another frame");
  f->correction = std::move(c->correction);
  f->corrected = true;
  return f;
}

namespace {
Status DecodeDepthLikePlane(std::span<const uint8_t> data, double quantum, PlaneCoding coding,
                            ibr::Frame* f) {
  return coding == PlaneCoding::kJpegXl
             ? DecodeDepthPlaneJxl(data, quantum, f)
             : DecodeDepthPlane(data, quantum, static_cast<Entropy>(coding), f);
}
}  // namespace

ibr::StatusOr<ibr::Frame> DecodeIFramePlanes(const StoredFrame& f, double depthQuantum) {
  ibr::Frame frame(f.camera);
  IBR_RETURN_IF_ERROR(
      f.colorCoding == PlaneCoding::kJpegXl
          ? DecodeColorPlaneJxl(f.color, &frame, f.colorStep)
          : DecodeColorPlane(f.color, static_cast<Entropy>(f.colorCoding), &frame, f.colorStep));
  IBR_RETURN_IF_ERROR(DecodeDepthLikePlane(f.depth, depthQuantum, f.depthCoding, &frame));
  if (!f.ids.empty())
    IBR_RETURN_IF_ERROR(DecodeObjectIdPlane(f.ids, static_cast<Entropy>(f.idCoding), &frame));
  if (!f.front.empty()) {
    ibr::Frame gap(f.camera);
    IBR_RETURN_IF_ERROR(DecodeDepthLikePlane(f.front, depthQuantum, f.frontCoding, &gap));
    frame.front.resize(frame.PixelCount());
    for (size_t i = 0; i < frame.PixelCount(); ++i) {
      // Both are multiples of the quantum below 2^24 of them: the difference is exact.
      if (std::isfinite(frame.depth[i]) != std::isfinite(gap.depth[i]) ||
          gap.depth[i] > frame.depth[i])
        return Status(StatusCode::kCorrupt, "front plane disagrees with the depth plane");
      frame.front[i] = std::isfinite(frame.depth[i]) ? frame.depth[i] - gap.depth[i]
                                                     : ibr::kBackgroundDepth;
    }
  }
  if (ibr::FrameChecksum(frame) != f.checksum)
    return Status(StatusCode::kCorrupt, "I-frame " + std::to_string(f.id) + " checksum differs");
  return frame;
}

std::vector<uint8_t> EncodeCorrectionPayload(uint32_t frameIndex, const Correction& c) {
  ByteWriter p;
  p.U32(frameIndex);
  p.U8(static_cast<uint8_t>(c.coding));
  p.U8(c.maxError);
  p.U32(c.pixels);
  p.U32(c.checksum);
  p.U32(static_cast<uint32_t>(c.mask.size()));
  p.Bytes(c.mask);
  p.U32(static_cast<uint32_t>(c.values.size()));
  p.Bytes(c.values);
  return p.bytes();
}

ibr::StatusOr<ParsedCorrection> ParseCorrectionPayload(std::span<const uint8_t> payload,
                                                       uint64_t pixels) {
  ByteReader p(payload);
  ParsedCorrection out;
  out.frameIndex = p.U32();
  Correction& c = out.correction;
  const uint8_t coding = p.U8();
  c.coding = static_cast<CorrectionCoding>(coding);
  c.maxError = p.U8();
  c.pixels = p.U32();
  c.checksum = p.U32();
  const uint8_t* data;
  uint32_t ml = p.U32();
  bool ok = p.Take(ml, &data);
  if (ok) c.mask.assign(data, data + ml);
  uint32_t vl = p.U32();
  ok = ok && p.Take(vl, &data);
  if (ok) c.values.assign(data, data + vl);
  if (!ok || !p.ok() || p.remaining() != 0 || coding < 1 || coding > 3 ||
      c.maxError > kMaxCorrectionError || c.pixels > pixels)
    return ibr::Status(ibr::StatusCode::kCorrupt, "CORR fields out of range");
  return out;
}

}  // namespace codec
