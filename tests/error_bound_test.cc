// The error-bounded mode: every decoded pixel within E of the full render, guaranteed.
#include <cstdlib>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "app/pipeline/archive_export.h"
#include "app/pipeline/scene_setup.h"
#include "codec/archive_decoder.h"
#include "codec/correction_coder.h"
#include "codec/plane_coder.h"
#include "ibr/camera_path.h"
#include "test_util.h"
#include "volume/phantom.h"
#include "volume/ray_caster.h"

namespace {

int WorstError(const ibr::Frame& a, const ibr::Frame& b) {
  int worst = 0;
  for (size_t i = 0; i < a.PixelCount(); ++i)
    worst = std::max({worst, std::abs(a.color[i].r - b.color[i].r),
                      std::abs(a.color[i].g - b.color[i].g), std::abs(a.color[i].b - b.color[i].b)});
  return worst;
}

TEST(Correction, BoundHoldsOnNoiseForEveryE) {
  std::mt19937 rng(5);
  ibr::Frame truth(LookAt({0, -100, 0}, {0, 0, 0}, 40, 30));
  for (auto& c : truth.color)
    c = {static_cast<uint8_t>(rng()), static_cast<uint8_t>(rng()), static_cast<uint8_t>(rng()), 255};
  for (int e : {0, 1, 3, 8, 64}) {
    ibr::Frame approx = truth;
    for (auto& c : approx.color) c.g = static_cast<uint8_t>(rng());  // large errors in green
    ibr::Frame encoderSide = approx;
    codec::Correction corr = codec::MakeCorrection(&encoderSide, truth, e);
    EXPECT_LE(WorstError(encoderSide, truth), e);
    ibr::Frame decoderSide = approx;
    ASSERT_TRUE(codec::ApplyCorrection(corr, &decoderSide).ok());
    EXPECT_EQ(decoderSide.color, encoderSide.color);
    if (e == 0) {
      EXPECT_EQ(decoderSide.color, truth.color);
    }
    auto damaged = corr;
    if (!damaged.values.empty()) damaged.values[damaged.values.size() / 2] ^= 0x55;
    ibr::Frame junk = approx;
    EXPECT_FALSE(codec::ApplyCorrection(damaged, &junk).ok());
    ibr::Frame intraSide = approx;  // the intra image keeps the bound on noise too
    codec::Correction intra = codec::MakeCorrection(&intraSide, truth, e, 3);
    EXPECT_LE(WorstError(intraSide, truth), e);
    ibr::Frame intraDecoded = approx;
    ASSERT_TRUE(codec::ApplyCorrection(intra, &intraDecoded).ok());
    EXPECT_EQ(intraDecoded.color, intraSide.color);
  }
}

// The residual's rounding in the error-bounded mode moves no value by more than E, for every E
// and byte (the largest step that does, up to the colour planes' limit).
TEST(Correction, TheResidualStepStaysWithinTheBound) {
  EXPECT_EQ(app::ResidualStep(-1), 1);
  EXPECT_EQ(app::ResidualStep(0), 1);
  EXPECT_EQ(app::ResidualStep(4), 9);
  EXPECT_EQ(app::ResidualStep(16), codec::kMaxColorStep);
  for (int e = 1; e <= 64; ++e) {
    std::vector<uint8_t> bytes(256);
    for (int v = 0; v < 256; ++v) bytes[v] = static_cast<uint8_t>(v);
    codec::QuantizeBytes(bytes, app::ResidualStep(e));
    int worst = 0;
    for (int v = 0; v < 256; ++v) worst = std::max(worst, std::abs(bytes[v] - v));
    EXPECT_LE(worst, e) << e;
    EXPECT_GE(worst, std::min(e, codec::kMaxColorStep / 2)) << e;  // the whole budget is used
  }
}

TEST(Correction, ArchiveDecodesWithinTheBoundOfTheFullRender) {
  vol::PhantomSpec spec;
  spec.kind = vol::PhantomKind::kHead;
  spec.dims = {48, 48, 48};
  spec.spacing = {4.5, 4.5, 4.5};
  vol::Volume v = vol::MakePhantom(spec).value();
  auto rc = vol::RayCaster::Create(v, vol::PresetTransferFunction("ct-skin").value(), {}).value();
  ibr::OrbitParams op;
  op.frames = 8;
  op.degrees = 40;
  auto poses = ibr::GenerateOrbit(op, v.geometry().WorldBounds(), 64, 64).value().poses;
  std::map<std::pair<int, int>, uint64_t> bytes;  // (E, step): the archive's size
  // Lossless I-frames, and the mode's default I-frame step (E: lossy I-frames, the bound kept by
  // the layer), which takes fewer bytes.
  for (const auto& [e, step] : {std::pair{0, 1},
                                {2, 1},
                                {8, 1},
                                {2, app::DefaultIFrameStep(2)},
                                {8, app::DefaultIFrameStep(8)}}) {
    ibr::EncoderSettings es;
    es.prediction.concavityThreshold = 4.5;
    es.policy.residualThreshold = 1.0;
    if (step > 1)
      es.transformIFrame = [step = step](ibr::Frame* f) { codec::QuantizeColor(f, step); };
    ibr::Encoder enc(*rc, rc->visibleBounds(), es);
    codec::ArchiveHeader header;
    header.width = header.height = 64;
    header.background = rc->background();
    header.bounds = rc->visibleBounds();
    header.concavityThreshold = 4.5;
    const std::string file = TestDir() + "/e.ibrac";
    auto writer = codec::ArchiveWriter::Create(file, header).value();
    std::vector<ibr::Frame> truth;
    int corrected = 0;
    for (size_t i = 0; i < poses.size(); ++i) {
      truth.emplace_back(ibr::Camera::FromPose(poses[i]).value());
      rc->RenderFrame(&truth.back());
      auto f = enc.Encode(truth.back().camera);
      auto x =
          app::WriteFrame(writer.get(), i, f, step, codec::kDefaultPlaneCoding, &truth.back(), e);
      ASSERT_TRUE(x.ok()) << x.status().message();
      corrected += x->correctedPixels > 0;
    }
    ASSERT_TRUE(writer->Finish().ok());
    EXPECT_GT(corrected, 0) << e;
    bytes[{e, step}] = writer->bytesWritten();
    auto reader = codec::ArchiveReader::Open(file).value();
    ASSERT_TRUE(reader->complete()) << reader->damage().message();
    codec::ArchiveDecoder dec(*reader);
    for (size_t k = 0; k < poses.size(); ++k) {
      auto frame = dec.DecodeFrame(k);
      ASSERT_TRUE(frame.ok()) << frame.status().message();
      EXPECT_LE(WorstError(*frame, truth[k]), e) << "frame " << k << " E " << e;
    }
  }
  EXPECT_EQ(app::DefaultIFrameStep(0), 1);
  EXPECT_EQ(app::DefaultIFrameStep(8), 8);
  EXPECT_LT(bytes[std::pair(8, 8)], bytes[std::pair(8, 1)]);
  EXPECT_LT(bytes[std::pair(2, 2)], bytes[std::pair(2, 1)]);
}

}  // namespace

namespace {
TEST(Correction, KeepsTheSmallestCodingAndEachDecodes) {
  std::mt19937 rng(9);
  ibr::Frame truth(LookAt({0, -100, 0}, {0, 0, 0}, 64, 48));
  for (auto& c : truth.color) c = {120, 130, 140, 255};
  std::set<codec::CorrectionCoding> seen;
  for (double density : {0.002, 0.9}) {
    ibr::Frame approx = truth;
    for (auto& c : approx.color)
      if ((rng() % 1000) < density * 1000) c.r = static_cast<uint8_t>(rng());
    for (int force : {0, 1, 2, 3}) {
      ibr::Frame enc = approx;
      codec::Correction corr = codec::MakeCorrection(&enc, truth, 2, force);
      if (force == 0) {
        EXPECT_LE(corr.mask.size() + corr.values.size(), corr.alternativeBytes);
      }
      seen.insert(corr.coding);
      ibr::Frame dec = approx;
      ASSERT_TRUE(codec::ApplyCorrection(corr, &dec).ok()) << force;
      EXPECT_EQ(dec.color, enc.color);
      EXPECT_LE(WorstError(dec, truth), 2);
    }
  }
  EXPECT_EQ(seen.size(), 3u);  // every coding decodes
}

// A prediction that is wrong nearly everywhere on a smooth picture (a fast turn's frame under a
// lossless bound): the intra image is the smallest coding and is kept, for every bound; it meets
// the bound, decodes to the encoder's pixels, and a damaged one is refused.
TEST(Correction, KeepsTheIntraImageWhenThePredictionFailsEverywhere) {
  std::mt19937 rng(11);
  ibr::Frame truth(LookAt({0, -100, 0}, {0, 0, 0}, 96, 64));
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 96; ++x)
      truth.color[y * 96 + x] = {static_cast<uint8_t>(2 * x), static_cast<uint8_t>(3 * y),
                                 static_cast<uint8_t>(x + y), 255};
  ibr::Frame approx = truth;
  for (auto& c : approx.color)
    c = {static_cast<uint8_t>(rng()), c.g, static_cast<uint8_t>(rng()), 255};
  for (int e : {0, 2, 7, 64}) {
    ibr::Frame enc = approx;
    codec::Correction corr = codec::MakeCorrection(&enc, truth, e);
    EXPECT_EQ(corr.coding, codec::CorrectionCoding::kIntraImage) << e;
    EXPECT_LT(corr.values.size(), corr.alternativeBytes) << e;
    EXPECT_LE(WorstError(enc, truth), e) << e;
    ibr::Frame dec = approx;
    ASSERT_TRUE(codec::ApplyCorrection(corr, &dec).ok()) << e;
    EXPECT_EQ(dec.color, enc.color) << e;
    if (e == 0) {
      EXPECT_EQ(dec.color, truth.color);
    }
    auto damaged = corr;
    damaged.values.resize(damaged.values.size() / 2);
    ibr::Frame junk = approx;
    EXPECT_FALSE(codec::ApplyCorrection(damaged, &junk).ok()) << e;
  }
}
}  // namespace
