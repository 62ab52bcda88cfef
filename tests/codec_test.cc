// Round trips of every plane and residual coder, on rendered frames and on extremes.
#include <cmath>
#include <cstring>
#include <random>

#include <gtest/gtest.h>
#include <hwy/targets.h>

#include "codec/entropy.h"
#include "codec/frame_payload.h"
#include "codec/plane_coder.h"
#include "codec/residual_coder.h"
#include "codec/ycocg_r.h"
#include "ibr/checksum.h"
#include "ibr/decoder.h"
#include "ibr/encoder.h"
#include "volume/phantom.h"
#include "volume/ray_caster.h"

namespace {

using codec::Entropy;

ibr::Camera Cam(int w, int h, ibr::Vec3 eye = {60, -300, 40}) {
  ibr::CameraPose p;
  p.eye = eye;
  p.target = {0, 0, 0};
  p.width = w;
  p.height = h;
  return ibr::Camera::FromPose(p).value();
}

ibr::Frame RenderedIFrame(int w, int h, double q = ibr::kDefaultDepthQuantum) {
  vol::PhantomSpec spec;
  spec.kind = vol::PhantomKind::kHead;
  spec.dims = {48, 48, 48};
  spec.spacing = {4.5, 4.5, 4.5};
  static vol::Volume v = vol::MakePhantom(spec).value();
  auto rc = vol::RayCaster::Create(v, vol::PresetTransferFunction("ct-skin").value(), {}).value();
  ibr::Frame f(Cam(w, h));
  rc->RenderFrame(&f);
  ibr::NormalizeIFrame(&f, q);
  return f;
}

ibr::Frame Noise(int w, int h, unsigned seed, double q = ibr::kDefaultDepthQuantum) {
  ibr::Frame f(Cam(w, h));
  std::mt19937 rng(seed);
  for (size_t i = 0; i < f.PixelCount(); ++i) {
    f.color[i] = {static_cast<uint8_t>(rng()), static_cast<uint8_t>(rng()),
                  static_cast<uint8_t>(rng()), 0};
    f.depth[i] =
        (rng() % 4 == 0) ? ibr::kBackgroundDepth : static_cast<float>(rng() % 100000) / 7.0f;
  }
  ibr::NormalizeIFrame(&f, q);
  return f;
}

void ExpectPlanesRoundTrip(const ibr::Frame& f, double q = ibr::kDefaultDepthQuantum) {
  for (Entropy e : {Entropy::kZlib, Entropy::kZstd}) {
    auto color = codec::EncodeColorPlane(f, e);
    auto depth = codec::EncodeDepthPlane(f, q, e);
    ibr::Frame back(f.camera);
    ASSERT_TRUE(codec::DecodeColorPlane(color, e, &back).ok());
    ASSERT_TRUE(codec::DecodeDepthPlane(depth, q, e, &back).ok());
    ASSERT_EQ(back.color, f.color);
    ASSERT_EQ(std::memcmp(back.depth.data(), f.depth.data(), 4 * f.PixelCount()), 0);
    // A damaged stream is an error, not a wrong picture.
    if (color.size() > 8) {
      auto bad = color;
      bad[bad.size() / 2] ^= 0xff;
      ibr::Frame junk(f.camera);
      auto s = codec::DecodeColorPlane(bad, e, &junk);
      if (s.ok()) {
        EXPECT_NE(junk.color, f.color);  // deflate may not notice; the chunk CRC will
      }
    }
    std::vector<uint8_t> truncated(depth.begin(), depth.begin() + depth.size() / 2);
    ibr::Frame junk(f.camera);
    EXPECT_FALSE(codec::DecodeDepthPlane(truncated, q, e, &junk).ok());
  }
}

TEST(PlaneCoder, RenderedFrameRoundTripsExactly) { ExpectPlanesRoundTrip(RenderedIFrame(96, 80)); }
TEST(PlaneCoder, NoiseRoundTripsExactly) { ExpectPlanesRoundTrip(Noise(37, 23, 7)); }
TEST(PlaneCoder, OnePixelAndAllBackground) {
  ExpectPlanesRoundTrip(Noise(1, 1, 3));
  ibr::Frame empty(Cam(16, 9));
  ibr::NormalizeIFrame(&empty, ibr::kDefaultDepthQuantum);
  ExpectPlanesRoundTrip(empty);
}

TEST(PlaneCoder, NormalizedDepthIsInQuantaForEveryQuantum) {
  for (double q = ibr::kFinestDepthQuantum; q <= 1.0; q *= 2) {
    ASSERT_TRUE(ibr::IsValidDepthQuantum(q));
    ibr::Frame f = RenderedIFrame(32, 32, q);
    for (float d : f.depth) {
      if (!std::isfinite(d)) continue;
      double k = d / q;
      ASSERT_EQ(k, std::floor(k)) << "quantum " << q;
    }
    ExpectPlanesRoundTrip(f, q);
    ExpectPlanesRoundTrip(Noise(37, 23, 11, q), q);
  }
  for (double bad : {0.0, -0.125, 0.1, 3.0, 2.0, 1.0 / 128, std::nan("")})
    EXPECT_FALSE(ibr::IsValidDepthQuantum(bad)) << bad;
}

class ResidualCoderTest : public ::testing::TestWithParam<codec::ResidualCoder> {};

TEST_P(ResidualCoderTest, RoundTripsEmptySparseAndFull) {
  ibr::Frame extracted = RenderedIFrame(64, 48);
  std::mt19937 rng(11);
  for (double fraction : {0.0, 0.05, 0.5, 1.0}) {
    std::vector<uint32_t> order;
    for (uint32_t i = 0; i < extracted.PixelCount(); ++i)
      if (fraction == 1.0 || (rng() % 1000) < fraction * 1000) order.push_back(i);
    std::vector<uint8_t> samples(3 * order.size());
    for (auto& b : samples) b = static_cast<uint8_t>(rng() % 64 + 100);
    // The encoder sees the final image (residual pixels filled); the decoder the extracted one.
    ibr::Frame final = extracted;
    for (size_t k = 0; k < order.size(); ++k)
      final.color[order[k]] = {samples[3 * k], samples[3 * k + 1], samples[3 * k + 2], 255};
    auto coded = codec::EncodeResidual(final, order, samples, GetParam());
    ibr::Frame holes = extracted;
    for (uint32_t i : order) holes.color[i] = {0, 0, 0, 0};
    std::vector<uint8_t> back;
    ASSERT_TRUE(codec::DecodeResidual(coded, GetParam(), holes, order, &back).ok()) << fraction;
    ASSERT_EQ(back, samples) << fraction;
    std::vector<uint8_t> cut(coded.begin(), coded.begin() + coded.size() / 2);
    if (!order.empty()) {
      EXPECT_FALSE(codec::DecodeResidual(cut, GetParam(), holes, order, &back).ok());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Coders, ResidualCoderTest,
                         ::testing::Values(codec::ResidualCoder::kRawZlib,
                                           codec::ResidualCoder::kPredictedZstd));

TEST(PlaneCoder, ObjectIdsRoundTripAndDamageIsRefused) {
  for (int kind = 0; kind < 3; ++kind) {
    ibr::Frame f(Cam(kind == 2 ? 1 : 53, kind == 2 ? 1 : 31));
    std::mt19937 rng(kind);
    f.objectId.resize(f.PixelCount());
    for (size_t i = 0; i < f.PixelCount(); ++i)  // blocks of ids, noise, the extremes
      f.objectId[i] = kind == 0 ? static_cast<uint16_t>((i / 7) % 3 == 0 ? 65535 : (i % 53) / 13)
                                : static_cast<uint16_t>(rng());
    for (Entropy e : {Entropy::kZlib, Entropy::kZstd}) {
      const std::vector<uint8_t> coded = codec::EncodeObjectIdPlane(f, e);
      ibr::Frame back(f.camera);
      ASSERT_TRUE(codec::DecodeObjectIdPlane(coded, e, &back).ok()) << kind;
      EXPECT_EQ(back.objectId, f.objectId) << kind;
      // Damage: a wrong count, a truncated stream, a stray byte after it.
      for (int damage = 0; damage < 3; ++damage) {
        std::vector<uint8_t> bad = coded;
        if (damage == 0) bad[0] ^= 1;
        if (damage == 1) bad.resize(bad.size() - 1);
        if (damage == 2) bad.push_back(0);
        ibr::Frame out(f.camera);
        EXPECT_FALSE(codec::DecodeObjectIdPlane(bad, e, &out).ok()) << kind << " " << damage;
      }
    }
  }
  // A piecewise-constant plane codes to a few bytes per boundary pixel.
  ibr::Frame halves(Cam(256, 256));
  halves.objectId.assign(halves.PixelCount(), 0);
  for (size_t i = 0; i < halves.PixelCount(); ++i) halves.objectId[i] = (i % 256) < 100 ? 3 : 0;
  EXPECT_LT(codec::EncodeObjectIdPlane(halves, Entropy::kZstd).size(), 200u);
}

TEST(Entropy, RefusesTheWrongSize) {
  std::vector<uint8_t> data(1000, 7);
  for (Entropy e : {Entropy::kZlib, Entropy::kZstd}) {
    auto c = codec::Compress(data, e);
    std::vector<uint8_t> out;
    EXPECT_TRUE(codec::Decompress(c, e, 1000, &out).ok());
    EXPECT_FALSE(codec::Decompress(c, e, 999, &out).ok());
    EXPECT_FALSE(codec::Decompress(c, e, 1001, &out).ok());
    EXPECT_FALSE(codec::Decompress({}, e, 1000, &out).ok());
    std::vector<uint8_t> stray = c;  // a complete stream with a byte after it
    stray.push_back(0);
    EXPECT_FALSE(codec::Decompress(stray, e, 1000, &out).ok()) << static_cast<int>(e);
  }
}

}  // namespace

namespace {
TEST(PlaneCoder, LossyColourDecodesToTheQuantizedFrameAndIsIdempotent) {
  for (int step : {2, 4, 7, 16}) {
    ibr::Frame f = RenderedIFrame(64, 48);
    ibr::Frame q = f;
    codec::QuantizeColor(&q, step);
    for (size_t i = 0; i < f.PixelCount(); ++i) {
      ASSERT_LE(std::abs(f.color[i].r - q.color[i].r),
                step / 2 + (f.color[i].r > 255 - step ? step : 0));
    }
    for (const ibr::Frame* src : {&f, &q}) {  // coding the original or its quantization: same
      auto coded = codec::EncodeColorPlane(*src, Entropy::kZstd, step);
      ibr::Frame back(f.camera);
      ASSERT_TRUE(codec::DecodeColorPlane(coded, Entropy::kZstd, &back, step).ok());
      for (size_t i = 0; i < f.PixelCount(); ++i) {
        ASSERT_EQ(back.color[i].r, q.color[i].r);
        ASSERT_EQ(back.color[i].g, q.color[i].g);
        ASSERT_EQ(back.color[i].b, q.color[i].b);
      }
    }
    EXPECT_LT(codec::EncodeColorPlane(f, Entropy::kZstd, step).size(),
              codec::EncodeColorPlane(f, Entropy::kZstd, 1).size());
  }
}
}  // namespace

namespace {
// JPEG XL planes (IFRM coder 3): exact on rendered frames, noise and one pixel; smaller than
// the MED coder on a rendered I-frame; another shape, garbage and truncation are refused.
void ExpectJxlPlanesRoundTrip(const ibr::Frame& f, int step, const char* what,
                              double quantum = ibr::kDefaultDepthQuantum) {
  ibr::Frame q = f;
  codec::QuantizeColor(&q, step);
  ibr::Frame back(f.camera);
  ASSERT_TRUE(codec::DecodeColorPlaneJxl(codec::EncodeColorPlaneJxl(f, step), &back, step).ok())
      << what;
  ASSERT_TRUE(codec::DepthFitsJxl(f, quantum)) << what;
  ASSERT_TRUE(
      codec::DecodeDepthPlaneJxl(codec::EncodeDepthPlaneJxl(f, quantum), quantum, &back).ok())
      << what;
  for (size_t i = 0; i < f.PixelCount(); ++i) {
    ASSERT_EQ(back.color[i], q.color[i]) << what << " " << i;
    ASSERT_TRUE(back.depth[i] == f.depth[i] ||
                (std::isinf(back.depth[i]) && std::isinf(f.depth[i])))
        << what << " " << i;
  }
}

TEST(PlaneCoder, JpegXlPlanesAreExactAndSmallerThanTheMedCoder) {
  const ibr::Frame rendered = RenderedIFrame(256, 256);
  for (int step : {1, 4}) {
    ExpectJxlPlanesRoundTrip(rendered, step, "rendered");
    ExpectJxlPlanesRoundTrip(Noise(37, 23, 5, 1.0), step, "noise", 1.0);  // up to 14,286 mm
    ExpectJxlPlanesRoundTrip(Noise(1, 1, 9, 1.0), step, "one pixel", 1.0);
  }
  const double q = ibr::kDefaultDepthQuantum;
  EXPECT_LT(codec::EncodeColorPlaneJxl(rendered).size(),
            codec::EncodeColorPlane(rendered, Entropy::kZstd).size());
  EXPECT_LT(codec::EncodeDepthPlaneJxl(rendered, q).size(),
            codec::EncodeDepthPlane(rendered, q, Entropy::kZstd).size());
  // Another size, garbage, a truncated plane, nothing: kCorrupt, never an abort.
  const std::vector<uint8_t> colour = codec::EncodeColorPlaneJxl(rendered);
  const std::vector<uint8_t> depth = codec::EncodeDepthPlaneJxl(rendered, q);
  ibr::Frame other(Cam(256, 255));
  EXPECT_FALSE(codec::DecodeColorPlaneJxl(colour, &other).ok());
  EXPECT_FALSE(codec::DecodeDepthPlaneJxl(depth, q, &other).ok());
  ibr::Frame same(rendered.camera);
  EXPECT_FALSE(codec::DecodeColorPlaneJxl(depth, &same).ok());  // a grey image is not RGB
  for (const auto* plane : {&colour, &depth}) {
    std::vector<uint8_t> cut(plane->begin(), plane->begin() + plane->size() / 2);
    EXPECT_FALSE(codec::DecodeColorPlaneJxl(cut, &same).ok());
    EXPECT_FALSE(codec::DecodeDepthPlaneJxl(cut, q, &same).ok());
  }
  std::vector<uint8_t> garbage(500);
  std::mt19937 rng(3);
  for (auto& b : garbage) b = static_cast<uint8_t>(rng());
  EXPECT_FALSE(codec::DecodeColorPlaneJxl(garbage, &same).ok());
  EXPECT_FALSE(codec::DecodeDepthPlaneJxl(garbage, q, &same).ok());
  EXPECT_FALSE(codec::DecodeColorPlaneJxl({}, &same).ok());
}

// Depth beyond 16 bits of quanta (8 m at 1/8 mm) does not fit JPEG XL: the I-frame payload
// codes that plane with zstd (coder 2) and the frame still decodes exactly.
TEST(PlaneCoder, DepthBeyondSixteenBitsFallsBackToZstdInsideAJpegXlIFrame) {
  ibr::Frame f = RenderedIFrame(40, 32);
  for (float& d : f.depth)
    if (std::isfinite(d)) d += 9000.0f;  // 72,000 quanta and more
  ibr::NormalizeIFrame(&f, ibr::kDefaultDepthQuantum);
  EXPECT_FALSE(codec::DepthFitsJxl(f, ibr::kDefaultDepthQuantum));
  const uint32_t sum = ibr::FrameChecksum(f);
  const std::vector<uint8_t> payload = codec::EncodeIFramePayload(
      3, 1, f, sum, 1, codec::PlaneCoding::kJpegXl, ibr::kDefaultDepthQuantum);
  auto stored = codec::ParseFramePayload(true, payload, 40, 32);
  ASSERT_TRUE(stored.ok()) << stored.status().message();
  EXPECT_EQ(stored->colorCoding, codec::PlaneCoding::kJpegXl);
  EXPECT_EQ(stored->depthCoding, codec::PlaneCoding::kZstd);
  auto back = codec::DecodeIFramePlanes(*stored, ibr::kDefaultDepthQuantum);
  ASSERT_TRUE(back.ok()) << back.status().message();
  for (size_t i = 0; i < f.PixelCount(); ++i)
    ASSERT_TRUE(back->depth[i] == f.depth[i] ||
                (std::isinf(back->depth[i]) && std::isinf(f.depth[i])));
  // An unknown coder (4) is refused by name.
  std::vector<uint8_t> bad = payload;
  bad[4 + 4 + 176 + 4] = 4;
  auto refused = codec::ParseFramePayload(true, bad, 40, 32);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("unknown plane coder"), std::string::npos);
}

// The 10-bit layout's RGB -> YCoCg-R, as codec/av1_coder.cc writes it (docs/format.md).
void ToYcocgR(int r, int g, int b, uint16_t* y, uint16_t* co, uint16_t* cg) {
  const int o = r - b, t = b + (o >> 1), q = g - t;
  *y = static_cast<uint16_t>(4 * (t + (q >> 1)));
  *co = static_cast<uint16_t>(2 * o + 512), *cg = static_cast<uint16_t>(2 * q + 512);
}

// Every RGB colour comes back exactly through the SIMD rows, at every SIMD width.
TEST(YcocgR, EveryColourComesBackAtEverySimdWidth) {
  constexpr int kWidth = 4096;
  std::vector<uint16_t> y(kWidth), co(kWidth), cg(kWidth);
  std::vector<uint8_t> rgb(3 * kWidth);
  for (int64_t target : hwy::SupportedAndGeneratedTargets()) {
    hwy::SetSupportedTargetsForTest(target);
    int wrong = 0;
    for (int row = 0; row < 4096; ++row) {
      for (int x = 0; x < kWidth; ++x) {
        const int c = row * kWidth + x;
        ToYcocgR(c >> 16, (c >> 8) & 255, c & 255, &y[x], &co[x], &cg[x]);
      }
      codec::YcocgRRowToRgb(y.data(), co.data(), cg.data(), kWidth, rgb.data());
      for (int x = 0; x < kWidth; ++x) {
        const int c = row * kWidth + x;
        wrong += rgb[3 * x] != (c >> 16) || rgb[3 * x + 1] != ((c >> 8) & 255) ||
                 rgb[3 * x + 2] != (c & 255);
      }
    }
    EXPECT_EQ(wrong, 0) << hwy::TargetName(target);
  }
  hwy::SetSupportedTargetsForTest(0);
}

// A lossy decoder's samples are any 10-bit values: the rows give what the pixel reference gives
// (rounding halves away from the offset, clamping), at every width's tail and SIMD width.
TEST(YcocgR, AnyTenBitSampleMatchesThePixelReference) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> any(0, 1023);
  const int edges[] = {0, 1, 2, 3, 510, 511, 512, 513, 514, 1021, 1022, 1023};
  for (int64_t target : hwy::SupportedAndGeneratedTargets()) {
    hwy::SetSupportedTargetsForTest(target);
    for (int width = 1; width <= 200; ++width) {
      std::vector<uint16_t> p[3];
      for (auto& plane : p)
        for (int x = 0; x < width; ++x)
          plane.push_back(static_cast<uint16_t>(x % 3 == 0 ? edges[any(rng) % 12] : any(rng)));
      std::vector<uint8_t> rgb(3 * width), want(3 * width);
      codec::YcocgRRowToRgb(p[0].data(), p[1].data(), p[2].data(), width, rgb.data());
      for (int x = 0; x < width; ++x)
        codec::YcocgRPixelToRgb(p[0][x], p[1][x], p[2][x], &want[3 * x]);
      EXPECT_EQ(rgb, want) << hwy::TargetName(target) << " width " << width;
    }
  }
  hwy::SetSupportedTargetsForTest(0);
}

}  // namespace
