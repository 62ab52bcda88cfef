#include "codec/correction_coder.h"

#include <algorithm>
#include <cstdlib>

#include "codec/entropy.h"
#include "codec/jpeg_xl.h"
#include "ibr/checksum.h"

namespace codec {

using ibr::Status;
using ibr::StatusCode;

namespace {

// The level of value v on the intra image's lattice: a multiple of `unit` within E of v (the
// nearest; clamping the top one to 255 only moves it closer).
inline uint8_t IntraLevel(int v, int maxError, int unit) {
  return static_cast<uint8_t>((v + maxError) / unit);
}
inline uint8_t FromIntraLevel(uint8_t level, int unit) {
  return static_cast<uint8_t>(std::min(255, level * unit));
}

// Coding 3's levels: the truth's, interleaved RGB.
std::vector<uint8_t> IntraLevels(const ibr::Frame& truth, int maxError) {
  const int unit = 2 * maxError + 1;
  const size_t n = truth.PixelCount();
  std::vector<uint8_t> levels(3 * n);
  for (size_t i = 0; i < n; ++i) {
    levels[3 * i] = IntraLevel(truth.color[i].r, maxError, unit);
    levels[3 * i + 1] = IntraLevel(truth.color[i].g, maxError, unit);
    levels[3 * i + 2] = IntraLevel(truth.color[i].b, maxError, unit);
  }
  return levels;
}

// Replaces the frame's RGB by the levels' values.
void ApplyIntraLevels(std::span<const uint8_t> levels, int maxError, ibr::Frame* frame) {
  const int unit = 2 * maxError + 1;
  for (size_t i = 0; i < frame->PixelCount(); ++i) {
    ibr::Rgba8& f = frame->color[i];
    f.r = FromIntraLevel(levels[3 * i], unit);
    f.g = FromIntraLevel(levels[3 * i + 1], unit);
    f.b = FromIntraLevel(levels[3 * i + 2], unit);
  }
}

Status ApplyIntraImage(const Correction& c, ibr::Frame* frame) {
  std::vector<uint8_t> levels;
  IBR_RETURN_IF_ERROR(
      DecodeJxlLossless(c.values, {frame->width(), frame->height(), 3, 8}, &levels));
  ApplyIntraLevels(levels, c.maxError, frame);
  return Status::Ok();
}

// The two zstd codings of the correction (1 and 2), applied to `final` as they are built.
struct SparseCodings {
  uint32_t pixels = 0;
  std::vector<uint8_t> mask, values, difference;
};

SparseCodings MakeSparseCodings(ibr::Frame* final, const ibr::Frame& truth, int maxError) {
  const int unit = 2 * maxError + 1;
  const size_t n = final->PixelCount();
  std::vector<uint8_t> bits((n + 7) / 8, 0);
  std::vector<int8_t> steps[3];
  std::vector<uint8_t> image(3 * n, 0);  // the difference image: the step of every pixel
  SparseCodings s;
  for (size_t i = 0; i < n; ++i) {
    ibr::Rgba8& f = final->color[i];
    const ibr::Rgba8& t = truth.color[i];
    const int d[3] = {t.r - f.r, t.g - f.g, t.b - f.b};
    if (std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])}) <= maxError) continue;
    bits[i / 8] |= static_cast<uint8_t>(1u << (i % 8));
    ++s.pixels;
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
  s.mask = Compress(bits, Entropy::kZstd, 15);
  std::vector<uint8_t> planar;
  for (int k = 0; k < 3; ++k)
    for (int8_t q : steps[k]) planar.push_back(static_cast<uint8_t>(q));
  s.values = Compress(planar, Entropy::kZstd, 15);
  s.difference = Compress(image, Entropy::kZstd, 15);
  return s;
}

}  // namespace

Correction MakeCorrection(ibr::Frame* final, const ibr::Frame& truth, int maxError, int force) {
  maxError = std::clamp(maxError, 0, kMaxCorrectionError);
  SparseCodings s = MakeSparseCodings(final, truth, maxError);
  const size_t maskAndValues = s.mask.size() + s.values.size();
  // The intra image is tried only where the sparse codings spend more than a bit a pixel (an
  // encoder-side rule for speed: tried on every frame, it never won at a bound above 0 on ch2's
  // orbit, zoom and fast turn; docs/evaluation.md).
  std::vector<uint8_t> levels, intra;
  if (force == 3 ||
      (force == 0 && std::min(maskAndValues, s.difference.size()) * 8 > final->PixelCount())) {
    levels = IntraLevels(truth, maxError);
    intra = EncodeJxlLossless(levels, {truth.width(), truth.height(), 3, 8});
  }
  const size_t sizes[3] = {maskAndValues, s.difference.size(),
                           intra.empty() ? SIZE_MAX : intra.size()};
  int pick = force;
  if (pick == 0) pick = static_cast<int>(std::min_element(sizes, sizes + 3) - sizes) + 1;
  Correction c;
  c.maxError = static_cast<uint8_t>(maxError);
  c.coding = static_cast<CorrectionCoding>(pick);
  c.pixels = s.pixels;
  c.alternativeBytes = SIZE_MAX;
  for (int k = 0; k < 3; ++k)
    if (k + 1 != pick) c.alternativeBytes = std::min(c.alternativeBytes, sizes[k]);
  if (c.alternativeBytes == SIZE_MAX) c.alternativeBytes = 0;
  if (pick == 1) {
    c.mask = std::move(s.mask), c.values = std::move(s.values);
  } else if (pick == 2) {
    c.values = std::move(s.difference);
  } else {
    c.values = std::move(intra);  // lossless: a decoder gets these levels back
    ApplyIntraLevels(levels, maxError, final);
  }
  c.checksum = ibr::FrameChecksum(*final);
  return c;
}

namespace {
Status ApplyMaskAndValues(const Correction& c, ibr::Frame* frame);
Status ApplyDifferenceImage(const Correction& c, ibr::Frame* frame);
}  // namespace

Status ApplyCorrection(const Correction& c, ibr::Frame* frame) {
  if (c.maxError > kMaxCorrectionError)
    return Status(StatusCode::kCorrupt, "correction bound out of range");
  if (c.pixels > frame->PixelCount())
    return Status(StatusCode::kCorrupt, "more corrections than pixels");
  if (c.coding == CorrectionCoding::kDifferenceImage) {
    IBR_RETURN_IF_ERROR(ApplyDifferenceImage(c, frame));
  } else if (c.coding == CorrectionCoding::kIntraImage) {
    IBR_RETURN_IF_ERROR(ApplyIntraImage(c, frame));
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
Status ApplyDifferenceImage(const Correction& c, ibr::Frame* frame) {
  const size_t n = frame->PixelCount();
  const int unit = 2 * c.maxError + 1;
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
  return Status::Ok();
}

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
