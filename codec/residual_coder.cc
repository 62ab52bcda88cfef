#include "codec/residual_coder.h"

namespace codec {

std::optional<ResidualCoder> ResidualCoderFromId(uint8_t id) {
  for (const ResidualCoderInfo& c : kResidualCoders)
    if (static_cast<uint8_t>(c.id) == id) return c.id;
  return std::nullopt;
}

std::optional<ResidualCoder> ResidualCoderFromName(std::string_view name) {
  for (const ResidualCoderInfo& c : kResidualCoders)
    if (name == c.name) return c.id;
  return std::nullopt;
}

const char* ResidualCoderName(ResidualCoder coder) {
  for (const ResidualCoderInfo& c : kResidualCoders)
    if (c.id == coder) return c.name;
  return "unknown";
}

std::string ResidualCoderNames() {
  std::string names;
  for (size_t i = 0; i < std::size(kResidualCoders); ++i)
    names += (i == 0                                ? ""
              : i + 1 == std::size(kResidualCoders) ? " or "
                                                    : ", ") +
             std::string(kResidualCoders[i].name);
  return names;
}

using ibr::Status;
using ibr::StatusCode;

namespace {

inline int Med(int a, int b, int c) {
  int mx = a > b ? a : b, mn = a > b ? b : a;
  if (c >= mx) return mn;
  if (c <= mn) return mx;
  return a + b - c;
}

// Prediction of pixel i's channel ch from the final image being rebuilt in scanline order.
inline int PredictChannel(const std::vector<ibr::Rgba8>& img, int w, uint32_t i, int ch) {
  const int x = static_cast<int>(i % w), y = static_cast<int>(i / w);
  auto at = [&](int xx, int yy) {
    const ibr::Rgba8& c = img[static_cast<size_t>(yy) * w + xx];
    return ch == 0 ? c.r : (ch == 1 ? c.g : c.b);
  };
  if (x == 0 && y == 0) return 0;
  if (y == 0) return at(x - 1, 0);
  if (x == 0) return at(0, y - 1);
  return Med(at(x - 1, y), at(x, y - 1), at(x - 1, y - 1));
}

}  // namespace

std::vector<uint8_t> EncodeResidual(const ibr::Frame& extracted, std::span<const uint32_t> order,
                                    std::span<const uint8_t> samples, ResidualCoder coder) {
  if (coder == ResidualCoder::kRawZlib) return Compress(samples, Entropy::kZlib);
  const int w = extracted.width();
  const size_t n = order.size();
  std::vector<ibr::Rgba8> img = extracted.color;
  std::vector<uint8_t> planes(3 * n);
  for (size_t k = 0; k < n; ++k) {
    const uint32_t i = order[k];
    int d[3];
    for (int ch = 0; ch < 3; ++ch) d[ch] = samples[3 * k + ch] - PredictChannel(img, w, i, ch);
    // Reversible colour transform of the differences: G, R-G, B-G (mod 256).
    planes[k] = static_cast<uint8_t>(d[1]);
    planes[n + k] = static_cast<uint8_t>(d[0] - d[1]);
    planes[2 * n + k] = static_cast<uint8_t>(d[2] - d[1]);
    img[i] = {samples[3 * k], samples[3 * k + 1], samples[3 * k + 2], 255};
  }
  return Compress(planes, Entropy::kZstd, 15);
}

Status DecodeResidual(std::span<const uint8_t> data, ResidualCoder coder,
                      const ibr::Frame& extracted, std::span<const uint32_t> order,
                      std::vector<uint8_t>* samples) {
  const size_t n = order.size();
  if (coder == ResidualCoder::kRawZlib) return Decompress(data, Entropy::kZlib, 3 * n, samples);
  if (coder != ResidualCoder::kPredictedZstd)
    return Status(StatusCode::kCorrupt, "unknown residual coder");
  std::vector<uint8_t> planes;
  IBR_RETURN_IF_ERROR(Decompress(data, Entropy::kZstd, 3 * n, &planes));
  const int w = extracted.width();
  std::vector<ibr::Rgba8> img = extracted.color;
  samples->resize(3 * n);
  for (size_t k = 0; k < n; ++k) {
    const uint32_t i = order[k];
    int g = static_cast<int8_t>(planes[k]);
    int dr = static_cast<uint8_t>(planes[n + k] + g);
    int db = static_cast<uint8_t>(planes[2 * n + k] + g);
    int d[3] = {dr, g, db};
    uint8_t c[3];
    for (int ch = 0; ch < 3; ++ch)
      c[ch] = static_cast<uint8_t>(d[ch] + PredictChannel(img, w, i, ch));
    for (int ch = 0; ch < 3; ++ch) (*samples)[3 * k + ch] = c[ch];
    img[i] = {c[0], c[1], c[2], 255};
  }
  return Status::Ok();
}

}  // namespace codec
