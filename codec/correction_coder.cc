#include "codec/correction_coder.h"

#include <algorithm>
#include <cstdlib>

#include "codec/entropy.h"
#include "ibr/checksum.h"

namespace codec {

using ibr::Status;
using ibr::StatusCode;

Correction MakeCorrection(ibr::Frame* final, const ibr::Frame& truth, int maxError, int force) {
  maxError = std::clamp(maxError, 0, kMaxCorrectionError);
  const int unit = 2 * maxError + 1;
  const size_t n = final->PixelCount();
  std::vector<uint8_t> bits((n + 7) / 8, 0);
  std::vector<int8_t> steps[3];
  std::vector<uint8_t> image(3 * n, 0);  // the difference image: the step of every pixel
  Correction c;
  c.maxError = static_cast<uint8_t>(maxError);
  for (size_t i = 0; i < n; ++i) {
    ibr::Rgba8& f = final->color[i];
    const ibr::Rgba8& t = truth.color[i];
    const int d[3] = {t.r - f.r, t.g - f.g, t.b - f.b};
    if (std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])}) <= maxError) continue;
    bits[i / 8] |= static_cast<uint8_t>(1u << (i % 8));
    ++c.pixels;
    uint8_t* ch[3] = {&f.r, &f.g, &f.b};
    for (int k = 0; k < 3; ++k) {
      // Round d / unit to nearest; |d| <= 255 so the step fits in int8 for unit >= 3, and for
      // unit 1 the value is the difference itself modulo 256.
      if (unit == 1) {  // exact: the difference modulo 256 restores the value itself
        *ch[k] = static_cast<uint8_t>(*ch[k] + d[k]);
        steps[k].push_back(static_cast<int8_t>(static_cast<uint8_t>(d[k])));
        image[k * n + i] = static_cast<uint8_t>(d[k]);
        continue;
      }
      int q = d[k] >= 0 ? (d[k] + maxError) / unit : -((-d[k] + maxError) / unit);
      int v = std::clamp(*ch[k] + q * unit, 0, 255);
      *ch[k] = static_cast<uint8_t>(v);
      steps[k].push_back(static_cast<int8_t>(q));
      image[k * n + i] = static_cast<uint8_t>(static_cast<int8_t>(q));
    }
  }
  c.mask = Compress(bits, Entropy::kZstd, 15);
  std::vector<uint8_t> planar;
  for (int k = 0; k < 3; ++k)
    for (int8_t q : steps[k]) planar.push_back(static_cast<uint8_t>(q));
  c.values = Compress(planar, Entropy::kZstd, 15);
  std::vector<uint8_t> diff = Compress(image, Entropy::kZstd, 15);
  const size_t maskAndValues = c.mask.size() + c.values.size();
  if (force == 2 || (force == 0 && diff.size() < maskAndValues)) {
    c.coding = CorrectionCoding::kDifferenceImage;
    c.mask.clear();
    c.values = std::move(diff);
    c.alternativeBytes = maskAndValues;
  } else {
    c.alternativeBytes = diff.size();
  }
  c.checksum = ibr::FrameChecksum(*final);
  return c;
}

namespace {
Status ApplyMaskAndValues(const Correction& c, ibr::Frame* frame);
}  // namespace

Status ApplyCorrection(const Correction& c, ibr::Frame* frame) {
  if (c.maxError > kMaxCorrectionError)
    return Status(StatusCode::kCorrupt, "correction bound out of range");
  const size_t n = frame->PixelCount();
  if (c.pixels > n) return Status(StatusCode::kCorrupt, "more corrections than pixels");
  const int unit = 2 * c.maxError + 1;
  if (c.coding == CorrectionCoding::kDifferenceImage) {
    std::vector<uint8_t> image;
    IBR_RETURN_IF_ERROR(Decompress(c.values, Entropy::kZstd, 3 * n, &image));
    for (size_t i = 0; i < n; ++i) {
      uint8_t* ch[3] = {&frame->color[i].r, &frame->color[i].g, &frame->color[i].b};
      for (int j = 0; j < 3; ++j) {
        const uint8_t stored = image[j * n + i];
        if (unit == 1)
          *ch[j] = static_cast<uint8_t>(*ch[j] + stored);
        else
          *ch[j] =
              static_cast<uint8_t>(std::clamp(*ch[j] + static_cast<int8_t>(stored) * unit, 0, 255));
      }
    }
  } else {
    if (c.coding != CorrectionCoding::kMaskAndValues)
      return Status(StatusCode::kCorrupt, "unknown correction coding");
    IBR_RETURN_IF_ERROR(ApplyMaskAndValues(c, frame));
  }
  if (ibr::FrameChecksum(*frame) != c.checksum)
    return Status(StatusCode::kCorrupt, "corrected image checksum differs");
  return Status::Ok();
}

namespace {
Status ApplyMaskAndValues(const Correction& c, ibr::Frame* frame) {
  const size_t n = frame->PixelCount();
  std::vector<uint8_t> bits, planar;
  IBR_RETURN_IF_ERROR(Decompress(c.mask, Entropy::kZstd, (n + 7) / 8, &bits));
  IBR_RETURN_IF_ERROR(
      Decompress(c.values, Entropy::kZstd, 3 * static_cast<size_t>(c.pixels), &planar));
  const int unit = 2 * c.maxError + 1;
  size_t k = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!(bits[i / 8] >> (i % 8) & 1)) continue;
    if (k >= c.pixels) return Status(StatusCode::kCorrupt, "correction mask and count disagree");
    uint8_t* ch[3] = {&frame->color[i].r, &frame->color[i].g, &frame->color[i].b};
    for (int j = 0; j < 3; ++j) {
      const uint8_t stored = planar[j * c.pixels + k];
      if (unit == 1) {
        *ch[j] = static_cast<uint8_t>(*ch[j] + stored);
      } else {
        int q = static_cast<int8_t>(stored);
        *ch[j] = static_cast<uint8_t>(std::clamp(*ch[j] + q * unit, 0, 255));
      }
    }
    ++k;
  }
  if (k != c.pixels) return Status(StatusCode::kCorrupt, "correction mask and count disagree");
  return Status::Ok();
}

}  // namespace

}  // namespace codec
