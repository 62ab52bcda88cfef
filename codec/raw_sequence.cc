#include "codec/raw_sequence.h"

#include <fstream>
#include <iterator>

#include "codec/byte_io.h"
#include "codec/camera_coder.h"

namespace codec {

using ibr::Status;
using ibr::StatusCode;

namespace {
constexpr char kMagic[8] = {'I', 'B', 'R', 'A', 'C', 'R', 'A', 'W'};
constexpr uint32_t kVersion = 2;  // 1: prediction rules, the front plane; 2: two references
constexpr uint32_t kMaxFrames = 1000000;
}  // namespace

RawFrame ToRawFrame(const ibr::EncodedFrame& f) {
  RawFrame r{f.type, f.references(), f.camera, f.checksum, f.iframe, f.residual};
  return r;
}

Status WriteRawSequence(const RawSequence& seq, const std::string& path) {
  ByteWriter w;
  for (char c : kMagic) w.U8(static_cast<uint8_t>(c));
  w.U32(kVersion);
  const ibr::Rgba8 bg = seq.prediction.background;
  w.U8(bg.r);
  w.U8(bg.g);
  w.U8(bg.b);
  w.U8(bg.a);
  for (int i = 0; i < 3; ++i) w.F64(seq.bounds.lo[i]);
  for (int i = 0; i < 3; ++i) w.F64(seq.bounds.hi[i]);
  w.F64(seq.prediction.concavityThreshold);
  w.U8(ibr::PredictionRuleBits(seq.prediction));
  w.U32(static_cast<uint32_t>(seq.frames.size()));
  for (const RawFrame& f : seq.frames) {
    w.U8(static_cast<uint8_t>(f.type));
    w.U32(f.references.primary);
    w.U8(f.references.second ? 1 : 0);
    w.U32(f.references.second.value_or(0));
    WriteCamera(f.camera, &w);
    w.U32(f.checksum);
    if (f.type == ibr::FrameType::kIFrame) {
      for (const ibr::Rgba8& c : f.iframe->color) {
        w.U8(c.r);
        w.U8(c.g);
        w.U8(c.b);
        w.U8(c.a);
      }
      for (float d : f.iframe->depth) w.F32(d);
      w.U8(f.iframe->front.empty() ? 0 : 1);
      for (float d : f.iframe->front) w.F32(d);
    } else {
      w.U32(static_cast<uint32_t>(f.residual.size()));
      w.Bytes(f.residual);
    }
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(w.bytes().data()),
            static_cast<std::streamsize>(w.bytes().size()));
  if (!out) return Status(StatusCode::kIoError, "cannot write " + path);
  return Status::Ok();
}

ibr::StatusOr<RawSequence> ReadRawSequence(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status(StatusCode::kNotFound, "cannot open " + path);
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
  ByteReader r(bytes);
  for (char c : kMagic)
    if (r.U8() != static_cast<uint8_t>(c))
      return Status(StatusCode::kCorrupt, path + ": not a raw ibrac sequence");
  if (uint32_t v = r.U32(); v != kVersion)
    return Status(StatusCode::kUnsupported, path + ": raw sequence version " + std::to_string(v));
  RawSequence seq;
  seq.prediction.background = {r.U8(), r.U8(), r.U8(), r.U8()};
  for (int i = 0; i < 3; ++i) seq.bounds.lo[i] = r.F64();
  for (int i = 0; i < 3; ++i) seq.bounds.hi[i] = r.F64();
  seq.prediction.concavityThreshold = r.F64();
  if (auto st = ibr::SetPredictionRuleBits(r.U8(), &seq.prediction); !st.ok())
    return Status(st.code(), path + ": " + st.message());
  const uint32_t count = r.U32();
  if (!r.ok()) return r.status(path);
  if (count > kMaxFrames) return Status(StatusCode::kTooLarge, path + ": too many frames");
  for (uint32_t i = 0; i < count; ++i) {
    RawFrame f;
    uint8_t type = r.U8();
    if (type > 1) return Status(StatusCode::kCorrupt, path + ": bad frame type");
    f.type = static_cast<ibr::FrameType>(type);
    f.references.primary = r.U32();
    const bool second = r.U8() != 0;
    const uint32_t secondId = r.U32();
    if (second) f.references.second = secondId;
    auto cam = ReadCamera(&r);
    if (!cam.ok()) return Status(cam.status().code(), path + ": " + cam.status().message());
    f.camera = *cam;
    f.checksum = r.U32();
    const size_t pixels = static_cast<size_t>(f.camera.width()) * f.camera.height();
    if (f.type == ibr::FrameType::kIFrame) {
      if (r.remaining() < pixels * 8)
        return Status(StatusCode::kNeedMoreBytes, path + ": I-frame ends early");
      auto frame = std::make_shared<ibr::Frame>(f.camera);
      for (size_t p = 0; p < pixels; ++p) frame->color[p] = {r.U8(), r.U8(), r.U8(), r.U8()};
      for (size_t p = 0; p < pixels; ++p) frame->depth[p] = r.F32();
      if (r.U8() != 0) {
        if (r.remaining() < pixels * 4)
          return Status(StatusCode::kNeedMoreBytes, path + ": I-frame ends early");
        frame->front.resize(pixels);
        for (size_t p = 0; p < pixels; ++p) frame->front[p] = r.F32();
      }
      f.iframe = frame;
    } else {
      uint32_t n = r.U32();
      if (n > pixels * 3 || n > r.remaining())
        return Status(StatusCode::kCorrupt, path + ": residual length out of range");
      const uint8_t* p;
      r.Take(n, &p);
      f.residual.assign(p, p + n);
    }
    if (!r.ok()) return r.status(path);
    seq.frames.push_back(std::move(f));
  }
  return seq;
}

}  // namespace codec
