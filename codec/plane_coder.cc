#include "codec/plane_coder.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "codec/jpeg_xl.h"

namespace codec {

using ibr::Status;
using ibr::StatusCode;

namespace {

// The median edge detector of LOCO-I / JPEG-LS: left a, above b, above-left c.
template <typename T>
inline T Med(T a, T b, T c) {
  T mx = a > b ? a : b, mn = a > b ? b : a;
  if (c >= mx) return mn;
  if (c <= mn) return mx;
  // In 64 bits: a damaged depth plane's int32 samples may be anywhere, and their sum must not
  // overflow (the wrong prediction is then caught by the checksum; found by payload_fuzz).
  return static_cast<T>(static_cast<int64_t>(a) + b - c);
}

// Neighbours of pixel (x, y) in a plane, zero outside.
template <typename T>
inline T Predict(const T* plane, int w, int x, int y) {
  T a = x > 0 ? plane[y * w + x - 1] : T(0);
  T b = y > 0 ? plane[(y - 1) * w + x] : a;
  T c = (x > 0 && y > 0) ? plane[(y - 1) * w + x - 1] : b;
  if (y == 0) return a;
  if (x == 0) return b;
  return Med(a, b, c);
}

}  // namespace

namespace {
inline uint8_t ToLevel(uint8_t c, int step) { return static_cast<uint8_t>((c + step / 2) / step); }
inline uint8_t FromLevel(uint8_t v, int step) {
  return static_cast<uint8_t>(std::min(255, v * step));
}
}  // namespace

void QuantizeColor(ibr::Frame* f, int step) {
  if (step <= 1) return;
  for (auto& c : f->color) {
    c.r = FromLevel(ToLevel(c.r, step), step);
    c.g = FromLevel(ToLevel(c.g, step), step);
    c.b = FromLevel(ToLevel(c.b, step), step);
  }
}

void QuantizeBytes(std::span<uint8_t> bytes, int step) {
  if (step <= 1) return;
  for (uint8_t& b : bytes) b = FromLevel(ToLevel(b, step), step);
}

std::vector<uint8_t> EncodeColorPlane(const ibr::Frame& f, Entropy method, int step) {
  step = std::clamp(step, 1, kMaxColorStep);
  const int w = f.width(), h = f.height();
  const size_t n = f.PixelCount();
  std::vector<uint8_t> planes[3];
  for (auto& p : planes) p.resize(n);
  for (size_t i = 0; i < n; ++i) {
    ibr::Rgba8 c = f.color[i];
    if (step > 1) c = {ToLevel(c.r, step), ToLevel(c.g, step), ToLevel(c.b, step), c.a};
    planes[0][i] = c.g;
    planes[1][i] = static_cast<uint8_t>(c.r - c.g);
    planes[2][i] = static_cast<uint8_t>(c.b - c.g);
  }
  std::vector<uint8_t> residual(3 * n);
  for (int ch = 0; ch < 3; ++ch)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        size_t i = static_cast<size_t>(y) * w + x;
        residual[ch * n + i] =
            static_cast<uint8_t>(planes[ch][i] - Predict(planes[ch].data(), w, x, y));
      }
  return Compress(residual, method);
}

Status DecodeColorPlane(std::span<const uint8_t> data, Entropy method, ibr::Frame* f, int step) {
  if (step < 1 || step > kMaxColorStep) return Status(StatusCode::kCorrupt, "bad colour step");
  const int w = f->width(), h = f->height();
  const size_t n = f->PixelCount();
  std::vector<uint8_t> residual;
  IBR_RETURN_IF_ERROR(Decompress(data, method, 3 * n, &residual));
  std::vector<uint8_t> planes[3];
  for (int ch = 0; ch < 3; ++ch) {
    planes[ch].resize(n);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        size_t i = static_cast<size_t>(y) * w + x;
        planes[ch][i] =
            static_cast<uint8_t>(residual[ch * n + i] + Predict(planes[ch].data(), w, x, y));
      }
  }
  for (size_t i = 0; i < n; ++i) {
    uint8_t g = planes[0][i];
    uint8_t r = static_cast<uint8_t>(planes[1][i] + g), b = static_cast<uint8_t>(planes[2][i] + g);
    if (step > 1) {
      r = FromLevel(r, step);
      g = FromLevel(g, step);
      b = FromLevel(b, step);
    }
    f->color[i].r = r;
    f->color[i].g = g;
    f->color[i].b = b;
  }
  return Status::Ok();
}

std::vector<uint8_t> EncodeDepthPlane(const ibr::Frame& f, double quantum, Entropy method) {
  const int w = f.width(), h = f.height();
  const size_t n = f.PixelCount();
  // Integer depth; background pixels take their left neighbour's value so prediction stays
  // smooth across them, and a flag plane (one bit each, bytes here: entropy coding packs it)
  // says which they are.
  std::vector<int32_t> q(n);
  std::vector<uint8_t> out(5 * n);
  for (int y = 0; y < h; ++y) {
    int32_t last = 0;
    for (int x = 0; x < w; ++x) {
      size_t i = static_cast<size_t>(y) * w + x;
      float d = f.depth[i];
      bool background = !std::isfinite(d);
      out[i] = background;
      q[i] = background ? last : static_cast<int32_t>(std::lrint(d / quantum));
      last = q[i];
    }
  }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      size_t i = static_cast<size_t>(y) * w + x;
      int64_t r = static_cast<int64_t>(q[i]) - Predict(q.data(), w, x, y);
      uint32_t z = static_cast<uint32_t>((r << 1) ^ (r >> 63));  // zigzag
      for (int b = 0; b < 4; ++b) out[n * (1 + b) + i] = static_cast<uint8_t>(z >> (8 * b));
    }
  return Compress(out, method);
}

Status DecodeDepthPlane(std::span<const uint8_t> data, double quantum, Entropy method,
                        ibr::Frame* f) {
  const int w = f->width(), h = f->height();
  const size_t n = f->PixelCount();
  std::vector<uint8_t> in;
  IBR_RETURN_IF_ERROR(Decompress(data, method, 5 * n, &in));
  std::vector<int32_t> q(n);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      size_t i = static_cast<size_t>(y) * w + x;
      uint32_t z = 0;
      for (int b = 0; b < 4; ++b) z |= static_cast<uint32_t>(in[n * (1 + b) + i]) << (8 * b);
      int64_t r = static_cast<int64_t>(z >> 1) ^ -static_cast<int64_t>(z & 1);
      q[i] = static_cast<int32_t>(r + Predict(q.data(), w, x, y));
    }
  for (size_t i = 0; i < n; ++i) {
    if (in[i] > 1) return Status(StatusCode::kCorrupt, "depth plane: bad background flag");
    if (in[i]) {
      f->depth[i] = ibr::kBackgroundDepth;
      f->color[i].a = 0;
    } else {
      f->depth[i] = static_cast<float>(q[i] * quantum);
      f->color[i].a = 255;
    }
  }
  return Status::Ok();
}

namespace {
// The id each pixel is predicted to have: its left neighbour's, the upper one's in the first
// column, 0 for pixel 0.
uint16_t PredictedId(const std::vector<uint16_t>& id, int w, size_t i) {
  if (i == 0) return 0;
  return i % static_cast<size_t>(w) != 0 ? id[i - 1] : id[i - static_cast<size_t>(w)];
}
}  // namespace

std::vector<uint8_t> EncodeObjectIdPlane(const ibr::Frame& f, Entropy method) {
  const size_t n = f.PixelCount();
  std::vector<uint8_t> flags(n), values;
  for (size_t i = 0; i < n; ++i) {
    const uint16_t id = f.objectId[i];
    if (id == PredictedId(f.objectId, f.width(), i)) continue;
    flags[i] = 1;
    values.push_back(static_cast<uint8_t>(id & 0xFF));
    values.push_back(static_cast<uint8_t>(id >> 8));
  }
  flags.insert(flags.end(), values.begin(), values.end());
  std::vector<uint8_t> out(4);  // how many ids differ from their prediction, then the bytes
  const uint32_t count = static_cast<uint32_t>(values.size() / 2);
  for (int b = 0; b < 4; ++b) out[b] = static_cast<uint8_t>(count >> (8 * b));
  const std::vector<uint8_t> packed = Compress(flags, method);
  out.insert(out.end(), packed.begin(), packed.end());
  return out;
}

Status DecodeObjectIdPlane(std::span<const uint8_t> data, Entropy method, ibr::Frame* f) {
  const size_t n = f->PixelCount();
  if (data.size() < 4) return Status(StatusCode::kCorrupt, "object id plane too short");
  const uint32_t count = data[0] | (data[1] << 8) | (data[2] << 16) | (uint32_t{data[3]} << 24);
  if (count > n) return Status(StatusCode::kCorrupt, "object id plane: more ids than pixels");
  std::vector<uint8_t> in;
  IBR_RETURN_IF_ERROR(Decompress(data.subspan(4), method, n + 2 * size_t{count}, &in));
  f->objectId.assign(n, 0);
  size_t next = n;
  for (size_t i = 0; i < n; ++i) {
    if (in[i] > 1) return Status(StatusCode::kCorrupt, "object id plane: bad flag");
    if (!in[i]) {
      f->objectId[i] = PredictedId(f->objectId, f->width(), i);
      continue;
    }
    if (next + 2 > in.size()) return Status(StatusCode::kCorrupt, "object id plane too short");
    const uint16_t id = static_cast<uint16_t>(in[next] | (in[next + 1] << 8));
    next += 2;
    if (id == PredictedId(f->objectId, f->width(), i))
      return Status(StatusCode::kCorrupt, "object id plane: a flagged id equals its prediction");
    f->objectId[i] = id;
  }
  if (next != in.size()) return Status(StatusCode::kCorrupt, "object id plane: bytes left over");
  return Status::Ok();
}

// JPEG XL planes (coder 3).

std::vector<uint8_t> EncodeColorPlaneJxl(const ibr::Frame& f, int step, int effort) {
  step = std::clamp(step, 1, kMaxColorStep);
  const size_t n = f.PixelCount();
  std::vector<uint8_t> rgb(3 * n);
  for (size_t i = 0; i < n; ++i) {
    rgb[3 * i] = ToLevel(f.color[i].r, step);
    rgb[3 * i + 1] = ToLevel(f.color[i].g, step);
    rgb[3 * i + 2] = ToLevel(f.color[i].b, step);
  }
  return EncodeJxlLossless(rgb, {f.width(), f.height(), 3, 8}, effort);
}

Status DecodeColorPlaneJxl(std::span<const uint8_t> data, ibr::Frame* f, int step) {
  if (step < 1 || step > kMaxColorStep) return Status(StatusCode::kCorrupt, "bad colour step");
  std::vector<uint8_t> rgb;
  IBR_RETURN_IF_ERROR(DecodeJxlLossless(data, {f->width(), f->height(), 3, 8}, &rgb));
  for (size_t i = 0; i < f->PixelCount(); ++i) {
    f->color[i].r = FromLevel(rgb[3 * i], step);
    f->color[i].g = FromLevel(rgb[3 * i + 1], step);
    f->color[i].b = FromLevel(rgb[3 * i + 2], step);
  }
  return Status::Ok();
}

bool DepthFitsJxl(const ibr::Frame& f, double quantum) {
  for (float d : f.depth)
    if (std::isfinite(d) && (d < 0 || std::lrint(d / quantum) > 0xFFFF)) return false;
  return true;
}

std::vector<uint8_t> EncodeDepthPlaneJxl(const ibr::Frame& f, double quantum, int effort) {
  const int w = f.width(), h = f.height();
  const size_t n = f.PixelCount();
  // The background mask, one bit a pixel, through zstd; the depth in quanta as 16-bit grey,
  // each background pixel taking its left neighbour's value (smooth for the predictor).
  std::vector<uint8_t> mask((n + 7) / 8);
  std::vector<uint16_t> q(n);
  for (int y = 0; y < h; ++y) {
    uint16_t last = 0;
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      const bool background = !std::isfinite(f.depth[i]);
      if (background) mask[i / 8] = static_cast<uint8_t>(mask[i / 8] | (1u << (i % 8)));
      q[i] = background ? last : static_cast<uint16_t>(std::lrint(f.depth[i] / quantum));
      last = q[i];
    }
  }
  const std::vector<uint8_t> packed = Compress(mask, Entropy::kZstd, 15);
  const std::vector<uint8_t> grey = EncodeJxlLossless(
      std::span(reinterpret_cast<const uint8_t*>(q.data()), 2 * n), {w, h, 1, 16}, effort);
  const uint32_t len = static_cast<uint32_t>(packed.size());
  std::vector<uint8_t> out;
  out.reserve(4 + packed.size() + grey.size());
  for (int b = 0; b < 4; ++b) out.push_back(static_cast<uint8_t>(len >> (8 * b)));
  out.insert(out.end(), packed.begin(), packed.end());
  out.insert(out.end(), grey.begin(), grey.end());
  return out;
}

Status DecodeDepthPlaneJxl(std::span<const uint8_t> data, double quantum, ibr::Frame* f) {
  const size_t n = f->PixelCount();
  if (data.size() < 4) return Status(StatusCode::kCorrupt, "depth plane too short");
  const uint32_t len = data[0] | (data[1] << 8) | (data[2] << 16) | (uint32_t{data[3]} << 24);
  if (len > data.size() - 4) return Status(StatusCode::kCorrupt, "depth plane: mask too long");
  std::vector<uint8_t> mask, grey;
  IBR_RETURN_IF_ERROR(Decompress(data.subspan(4, len), Entropy::kZstd, (n + 7) / 8, &mask));
  IBR_RETURN_IF_ERROR(
      DecodeJxlLossless(data.subspan(4 + len), {f->width(), f->height(), 1, 16}, &grey));
  for (size_t i = 0; i < n; ++i) {
    if (mask[i / 8] >> (i % 8) & 1) {
      f->depth[i] = ibr::kBackgroundDepth;
      f->color[i].a = 0;
    } else {
      uint16_t v;
      std::memcpy(&v, grey.data() + 2 * i, 2);
      f->depth[i] = static_cast<float>(v * quantum);
      f->color[i].a = 255;
    }
  }
  return Status::Ok();
}

}  // namespace codec
