// The video coding (archive v2): AV1 with R_I's warp as a reference, lossy depth, predicted
// references; the decoder must equal the encoder bit for bit (issue 12).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <sched.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "codec/archive.h"
#include "codec/archive_decoder.h"
#include "codec/av1_coder.h"
#include "codec/av1_unit.h"
#include "codec/camera_coder.h"
#include "codec/depth_coder.h"
#include "codec/entropy.h"
#include "codec/frame_payload.h"
#include "codec/lookahead_video.h"
#include "codec/warp_video.h"
#include "ibr/camera_path.h"
#include "ibr/checksum.h"
#include "ibr/image_based_renderer.h"
#include "ibr/image_metrics.h"
#include "scene_util.h"
#include "test_util.h"
#include "volume/phantom.h"
#include "volume/ray_caster.h"

namespace {

using ibr::Camera;
using ibr::Frame;

// A bright disc moving over a textured background: RGB, 3 bytes a pixel.
std::vector<uint8_t> MovingDisc(int w, int h, int t) {
  std::vector<uint8_t> p(static_cast<size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double d = std::hypot(x - (w / 3 + 4.0 * t), y - h / 2.0);
      const int v = d < h / 3.0 ? 220 - static_cast<int>(d) : 30 + (x * 7 + y * 3) % 40;
      uint8_t* q = &p[(static_cast<size_t>(y) * w + x) * 3];
      q[0] = static_cast<uint8_t>(v), q[1] = static_cast<uint8_t>(v * 3 / 4 + x / 8);
      q[2] = static_cast<uint8_t>(v / 2 + y / 4);
    }
  return p;
}

struct Coded {
  size_t bytes = 0;
  int mismatches = 0;
};

// Codes 8 frames; from frame 2 on, `warpOf(t)` (when set) is offered to the encoder and
// `decoderWarpOf(t)` given to the decoder.
template <typename W, typename D>
Coded CodeSequence(codec::Av1Layout layout, W warpOf, D decoderWarpOf) {
  const int w = 96, h = 64;
  codec::Av1Settings s;
  s.layout = layout;
  s.cpuUsed = 8;
  auto enc = codec::Av1Encoder::Create(w, h, s).value();
  auto dec = codec::Av1Decoder::Create(w, h, layout).value();
  Coded out;
  for (int t = 0; t < 8; ++t) {
    const std::vector<uint8_t> src = MovingDisc(w, h, t);
    std::vector<uint8_t> warp, decWarp;
    if (t >= 2) warp = warpOf(t), decWarp = decoderWarpOf(t);
    std::vector<uint8_t> recon;
    auto unit = enc->Encode(src, warp, t == 0, &recon);
    EXPECT_TRUE(unit.ok()) << unit.status().ToString();
    if (!unit.ok()) return out;
    auto shown = dec->Decode(*unit, decWarp);
    EXPECT_TRUE(shown.ok()) << t << ": " << shown.status().ToString();
    if (!shown.ok()) return out;
    out.mismatches += *shown != recon;
    out.bytes += unit->size();
  }
  return out;
}

TEST(Av1Coder, DecoderEqualsTheEncodersReconstructionForEveryLayout) {
  for (auto layout : {codec::Av1Layout::kGbr444, codec::Av1Layout::kYcocg444,
                      codec::Av1Layout::kYcocg420, codec::Av1Layout::kYcocgR444x10}) {
    auto warp = [](int t) { return MovingDisc(96, 64, t - 1); };
    Coded c = CodeSequence(layout, warp, warp);
    EXPECT_EQ(c.mismatches, 0) << codec::Av1LayoutName(layout);
    EXPECT_GT(c.bytes, 0u);
  }
}

// The AV1 units of a moving disc at 256x192 (three superblock rows for the encoder's threads).
std::vector<std::vector<uint8_t>> DiscUnits() {
  codec::Av1Settings s;
  s.cpuUsed = 8;  // the interactive speed (which once coded on two threads)
  auto enc = codec::Av1Encoder::Create(256, 192, s).value();
  std::vector<std::vector<uint8_t>> units;
  for (int t = 0; t < 4; ++t) {
    auto unit = enc->Encode(MovingDisc(256, 192, t), {}, t == 0, nullptr);
    EXPECT_TRUE(unit.ok()) << unit.status().ToString();
    if (unit.ok()) units.push_back(std::move(unit).value());
  }
  return units;
}

// The encoder runs libaom on a fixed number of threads (one since 2026-12-25: two broke the closed
// loop, LiveSession.TheCompactCodingStaysExactWhenTheCameraTurnsFast): its bytes must not depend
// on how they are scheduled. Encoded again with the process pinned to one core (libaom's threads
// inherit the affinity of the thread that opens the encoder), every unit is the same.
// dav1d shows the units that take no warp, libaom takes over at a warp (decoding again the
// units since the key frame) and dav1d again from the next key frame: every frame the same as
// libaom alone and as the encoder's reconstruction, at every layout; a look-ahead stream (no
// warp) entirely by dav1d.
TEST(Av1Coder, Dav1dShowsWhatLibaomShowsAndHandsOverAtAWarp) {
  const int w = 96, h = 64;
  for (auto layout : {codec::Av1Layout::kGbr444, codec::Av1Layout::kYcocg444,
                      codec::Av1Layout::kYcocg420, codec::Av1Layout::kYcocgR444x10}) {
    codec::Av1Settings s;
    s.layout = layout, s.cpuUsed = 8;
    auto enc = codec::Av1Encoder::Create(w, h, s).value();
    auto both = codec::Av1Decoder::Create(w, h, layout).value();
    auto aom = codec::Av1Decoder::Create(w, h, layout, codec::Av1DecoderBackend::kLibaom).value();
    int mismatches = 0;
    for (int t = 0; t < 14; ++t) {
      const bool key = t == 0 || t == 7;
      const bool warped = (t >= 4 && t <= 5) || t >= 11;  // from 2 frames after each key frame
      const std::vector<uint8_t> warp = warped ? MovingDisc(w, h, t - 1) : std::vector<uint8_t>();
      // A second key frame from a new encoder (libaom 3.6 codes the frame after a forced key
      // frame as another); the decoders go on.
      if (t == 7) enc = codec::Av1Encoder::Create(w, h, s).value();
      std::vector<uint8_t> recon;
      auto unit = enc->Encode(MovingDisc(w, h, t), warp, key, &recon);
      ASSERT_TRUE(unit.ok()) << t << ": " << unit.status().ToString();
      auto a = both->Decode(*unit, warp), b = aom->Decode(*unit, warp);
      ASSERT_TRUE(a.ok() && b.ok()) << t << ": " << a.status().ToString();
      mismatches += (*a != *b) + (*a != recon);
    }
    EXPECT_EQ(mismatches, 0) << codec::Av1LayoutName(layout);
    EXPECT_EQ(both->FramesByDav1d(), 4u + 4u) << codec::Av1LayoutName(layout);  // 0-3, 7-10
    EXPECT_EQ(aom->FramesByDav1d(), 0u);
  }
  auto lookahead = codec::Av1LookaheadEncoder::Create(w, h, {}, 8).value();
  std::vector<std::vector<uint8_t>> units;
  for (int t = 0; t <= 12; ++t) {
    auto out = t < 12 ? lookahead->Push(MovingDisc(w, h, t)) : lookahead->Flush();
    ASSERT_TRUE(out.ok()) << out.status().ToString();
    for (auto& u : *out) units.push_back(std::move(u));
  }
  ASSERT_EQ(units.size(), 12u);
  const codec::Av1Layout layout = codec::Av1Settings{}.layout;
  auto both = codec::Av1Decoder::Create(w, h, layout).value();
  auto aom = codec::Av1Decoder::Create(w, h, layout, codec::Av1DecoderBackend::kLibaom).value();
  for (size_t t = 0; t < units.size(); ++t)
    EXPECT_EQ(*both->Decode(units[t], {}), *aom->Decode(units[t], {})) << t;
  EXPECT_EQ(both->FramesByDav1d(), 12u);
}

TEST(Av1Coder, TheEncodersBytesDoNotDependOnTheScheduling) {
  const std::vector<std::vector<uint8_t>> free = DiscUnits();
  cpu_set_t was, one;
  ASSERT_EQ(sched_getaffinity(0, sizeof(was), &was), 0);
  CPU_ZERO(&one);
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &was)) {
      CPU_SET(c, &one);
      break;
    }
  ASSERT_EQ(sched_setaffinity(0, sizeof(one), &one), 0);
  const std::vector<std::vector<uint8_t>> pinned = DiscUnits();
  ASSERT_EQ(sched_setaffinity(0, sizeof(was), &was), 0);
  ASSERT_EQ(free.size(), 4u);
  EXPECT_EQ(pinned, free);
  EXPECT_GT(free[1].size(), 0u);
}

// YCoCg-R in 10 bits is reversible: at quantizer 0 (AV1's lossless mode) the RGB comes back
// exactly; the 8-bit YCoCg drops bits in the transform itself.
TEST(Av1Coder, TenBitYcocgRIsLosslessAtQuantizerZero) {
  for (auto layout : {codec::Av1Layout::kYcocgR444x10, codec::Av1Layout::kYcocg444}) {
    codec::Av1Settings s;
    s.layout = layout, s.quantizer = 0, s.cpuUsed = 8;
    auto enc = codec::Av1Encoder::Create(96, 64, s).value();
    auto dec = codec::Av1Decoder::Create(96, 64, layout).value();
    for (int t = 0; t < 3; ++t) {
      const std::vector<uint8_t> src = MovingDisc(96, 64, t);
      std::vector<uint8_t> recon;
      auto unit = enc->Encode(src, {}, t == 0, &recon);
      ASSERT_TRUE(unit.ok()) << unit.status().ToString();
      auto shown = dec->Decode(*unit, {});
      ASSERT_TRUE(shown.ok()) << shown.status().ToString();
      EXPECT_EQ(*shown, recon);
      if (layout == codec::Av1Layout::kYcocgR444x10)
        EXPECT_EQ(*shown, src) << t;
      else
        EXPECT_NE(*shown, src) << t;
    }
  }
}

TEST(Av1Coder, TheWarpIsUsedAsAReference) {
  auto none = [](int) { return std::vector<uint8_t>(); };
  auto oracle = [](int t) { return MovingDisc(96, 64, t); };
  auto wrong = [](int t) { return MovingDisc(96, 64, t + 3); };
  for (auto layout : {codec::Av1Layout::kYcocg444, codec::Av1Layout::kYcocgR444x10}) {
    const Coded plain = CodeSequence(layout, none, none);
    const Coded withOracle = CodeSequence(layout, oracle, oracle);
    // The frame itself as the extra reference: the six frames after the first two cost little.
    EXPECT_LT(withOracle.bytes * 10, plain.bytes * 8) << withOracle.bytes << " vs " << plain.bytes;
  }
  // A decoder handed another warp than the encoder's rebuilds other pictures.
  const Coded diverged = CodeSequence(codec::Av1Layout::kYcocg444, oracle, wrong);
  EXPECT_GT(diverged.mismatches, 0);
}

TEST(Av1Coder, NoWarpOnAKeyFrameOrTheNextAndBadInputsRefused) {
  auto enc = codec::Av1Encoder::Create(32, 32, {}).value();
  const std::vector<uint8_t> src(32 * 32 * 3, 100);
  EXPECT_FALSE(enc->Encode(src, src, true, nullptr).ok());
  EXPECT_TRUE(enc->Encode(src, {}, true, nullptr).ok());
  EXPECT_FALSE(enc->Encode(src, src, false, nullptr).ok());  // the frame after the key frame
  EXPECT_FALSE(enc->Encode(std::vector<uint8_t>(10), {}, false, nullptr).ok());
  EXPECT_FALSE(codec::Av1Encoder::Create(0, 32, {}).ok());
  codec::Av1Settings bad;
  bad.quantizer = 64;
  EXPECT_FALSE(codec::Av1Encoder::Create(32, 32, bad).ok());
}

TEST(Av1Coder, GarbageAndTruncatedUnitsAreErrorsNotCrashes) {
  auto enc = codec::Av1Encoder::Create(48, 32, {}).value();
  auto unit = enc->Encode(MovingDisc(48, 32, 0), {}, true, nullptr).value();
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    auto dec = codec::Av1Decoder::Create(48, 32, codec::Av1Layout::kYcocg444).value();
    std::vector<uint8_t> bad = unit;
    if (trial % 2) {
      bad.resize(rng() % bad.size());
    } else {
      for (int k = 0; k < 8; ++k) bad[rng() % bad.size()] ^= static_cast<uint8_t>(1 + rng() % 255);
    }
    (void)dec->Decode(bad, {});  // any answer but a crash; bit flips may still decode
  }
  auto dec = codec::Av1Decoder::Create(48, 32, codec::Av1Layout::kYcocg444).value();
  EXPECT_FALSE(dec->Decode(std::vector<uint8_t>(40, 0xAB), {}).ok());
  // A warp before any frame: no slot to put it in.
  EXPECT_FALSE(dec->Decode(unit, MovingDisc(48, 32, 0)).ok());
  // A stream of another size than the header says.
  auto other = codec::Av1Decoder::Create(64, 32, codec::Av1Layout::kYcocg444).value();
  EXPECT_FALSE(other->Decode(unit, {}).ok());
}

struct Scene {
  vol::Volume volume;
  std::unique_ptr<vol::RayCaster> caster;
  ibr::Box3 bounds;
  double voxel;
  explicit Scene(vol::Volume v, const char* tf = "ct-skin") : volume(std::move(v)) {
    caster = vol::RayCaster::Create(volume, vol::PresetTransferFunction(tf).value(), {}).value();
    bounds = caster->visibleBounds();
    const auto& sp = volume.geometry().spacing;
    voxel = std::min({sp.x, sp.y, sp.z});
  }
  codec::VideoStreamInfo Info(const Camera& c) const {
    codec::VideoStreamInfo info;
    info.width = c.width(), info.height = c.height();
    info.bounds = bounds;
    info.prediction.concavityThreshold = voxel;
    info.prediction.background = caster->background();
    info.depthQuantum = 0.5;
    return info;
  }
  // A video-coded archive's header for this scene at size x size (the layout bits left clear).
  codec::ArchiveHeader VideoHeader(int size) const {
    codec::ArchiveHeader h;
    h.width = h.height = size;
    h.bounds = bounds;
    h.concavityThreshold = voxel;
    h.background = caster->background();
    h.depthQuantum = 0.5;
    h.coding = codec::Coding::kVideo;
    return h;
  }
};

vol::Volume Head(int n = 64) { return HeadPhantom(n); }

std::vector<Camera> Orbit(const ibr::Box3& b, int n, double degrees, int size, double dist = 2.5) {
  return OrbitCameras(b, n, degrees, size, dist);
}

// A camera's 176 bytes: two cameras are the same when these are.
std::vector<uint8_t> CameraBytes(const Camera& c) {
  codec::ByteWriter w;
  codec::WriteCamera(c, &w);
  return std::move(w.bytes());
}

// The context of a frame after `previous` in the layout before the lean one.
codec::VideoPayloadContext After(const Camera& previous) { return {false, &previous, 0}; }

TEST(DepthCoder, LossyDepthKeepsTheMaskAndStaysCloseAtFineQuality) {
  Scene scene(Head());
  Camera cam = Orbit(scene.bounds, 1, 10, 96)[0];
  Frame f(cam);
  scene.caster->RenderFrame(&f);
  ibr::NormalizeIFrame(&f, 0.5);
  auto enc = codec::Av1PlaneEncoder::Create(96, 96, 0, 6).value();
  auto bytes = codec::EncodeLossyDepth(f, 0.5, enc.get());
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  auto dec = codec::Av1PlaneDecoder::Create(96, 96).value();
  Frame g(cam);
  ASSERT_TRUE(codec::DecodeLossyDepth(*bytes, 0.5, dec.get(), &g).ok());
  int maskErrors = 0, foreground = 0;
  double worst = 0;
  for (size_t i = 0; i < f.PixelCount(); ++i) {
    const bool a = f.depth[i] != ibr::kBackgroundDepth, b = g.depth[i] != ibr::kBackgroundDepth;
    maskErrors += a != b;
    foreground += a;
    if (a && b) worst = std::max(worst, std::abs(double(f.depth[i]) - g.depth[i]));
  }
  EXPECT_GT(foreground, 1000);
  EXPECT_LT(maskErrors, foreground / 100);
  EXPECT_LT(worst, 16.0);  // mm; the step here is 0.5 mm and the coder at its finest
  // Damaged bytes: one-line errors.
  std::vector<uint8_t> cut(bytes->begin(), bytes->begin() + 6);
  EXPECT_FALSE(codec::DecodeLossyDepth(cut, 0.5, dec.get(), &g).ok());
}

struct Encoded {
  std::vector<codec::VideoFrame> frames;
  std::vector<Frame> finals;
  double psnrMin = 1e9;
};

Encoded EncodeVideo(const Scene& scene, const std::vector<Camera>& cams,
                    const codec::VideoStreamInfo& info, const codec::VideoSettings& s) {
  auto enc = codec::VideoEncoder::Create(*scene.caster, info, s).value();
  Encoded out;
  for (const Camera& c : cams) {
    auto e = enc->Encode(c);
    EXPECT_TRUE(e.ok()) << e.status().ToString();
    if (!e.ok()) break;
    out.psnrMin = std::min(out.psnrMin, ibr::Psnr(e->finalImage, e->render));
    out.frames.push_back(e->frame);
    out.finals.push_back(e->finalImage);
  }
  return out;
}

void ExpectDecodesExactly(const codec::VideoStreamInfo& info, const Encoded& enc, int threads) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  auto dec = codec::VideoDecoder::Create(info).value();
  for (size_t i = 0; i < enc.frames.size(); ++i) {
    auto f = dec->Decode(enc.frames[i]);
    ASSERT_TRUE(f.ok()) << i << ": " << f.status().ToString();
    ASSERT_EQ(f->color, enc.finals[i].color) << "frame " << i;
  }
}

// The warp's likely rules, as `ibrac encode --coding video` writes them (SetVideoCoding).
codec::VideoStreamInfo Likely(codec::VideoStreamInfo info) {
  info.prediction.silhouetteGuard = false;
  info.backgroundFromColour = info.predictedReferences;
  info.prediction.concavityThreshold *= codec::kLikelyThresholdScale;
  return info;
}

TEST(VideoCoding, DecoderEqualsEncoderAtEverySettingAndThreadCount) {
  Scene scene(Head());
  auto cams = Orbit(scene.bounds, 10, 120, 96);
  for (bool likely : {true, false})
    for (bool predicted : {true, false})
      for (bool lossy : {true, false}) {
        codec::VideoStreamInfo info = scene.Info(cams[0]);
        info.predictedReferences = predicted, info.lossyDepth = lossy;
        if (likely) info = Likely(info);
        codec::VideoSettings s;
        s.av1.cpuUsed = 8;
        s.anchorEvery = 4;
        s.warpMinDegrees = 0;  // always
        Encoded enc = EncodeVideo(scene, cams, info, s);
        ASSERT_EQ(enc.frames.size(), cams.size());
        int warped = 0, anchors = 0;
        for (const auto& f : enc.frames) warped += f.warped, anchors += f.anchor;
        EXPECT_EQ(warped, 8);   // every frame but the key frame and the one after it
        EXPECT_EQ(anchors, 3);  // frames 0, 4, 8
        EXPECT_GT(enc.psnrMin, 30.0);
        for (int threads : {1, 2, 8}) ExpectDecodesExactly(info, enc, threads);
      }
}

// The client's preview in the video coding: the warp of the last decoded frame, full size and
// as a coarse pass (every second pixel each way, the previous frame sampled at the coarse
// pixels, enlarged); and decoding after previews still gives the encoder's frames bit for bit.
// At 97x97: a warp of a frame whose sides are not multiples of 8 aborted the process in libaom
// (AV1_SET_REFERENCE's copy asserts the buffers' aligned widths agree) on both sides.
TEST(VideoCoding, PreviewAndItsCoarsePassLeaveDecodingExact) {
  Scene scene(Head());
  auto cams = Orbit(scene.bounds, 6, 60, 97);  // not a multiple of 8 (libaom's buffers are)
  codec::VideoStreamInfo info = scene.Info(cams[0]);
  codec::VideoSettings s;
  s.av1.cpuUsed = 8;
  s.warpMinDegrees = 0;
  Encoded enc = EncodeVideo(scene, cams, info, s);
  ASSERT_EQ(enc.frames.size(), cams.size());
  auto dec = codec::VideoDecoder::Create(info).value();
  EXPECT_EQ(dec->Preview(cams[0]).status().code(), ibr::StatusCode::kNotFound);
  for (size_t i = 0; i < cams.size(); ++i) {
    if (i > 0) {
      auto full = dec->Preview(cams[i]);
      const Camera small = Camera::FromPose(ibr::CoarsePose(cams[i], 2)).value();
      auto coarse = dec->Preview(small);
      ASSERT_TRUE(full.ok() && coarse.ok()) << i;
      EXPECT_EQ(full->width(), 97);
      ASSERT_EQ(coarse->width(), 49);
      EXPECT_GT(ibr::Psnr(ibr::Enlarged(*coarse, cams[i], 2), *full), 20.0) << i;
    }
    auto f = dec->Decode(enc.frames[i]);
    ASSERT_TRUE(f.ok()) << i << ": " << f.status().ToString();
    ASSERT_EQ(f->color, enc.finals[i].color) << "frame " << i;
  }
}

TEST(VideoCoding, WithoutTheWarpNoDepthIsSent) {
  Scene scene(Head());
  auto cams = Orbit(scene.bounds, 5, 40, 64);
  codec::VideoStreamInfo info = scene.Info(cams[0]);
  codec::VideoSettings s;
  s.av1.cpuUsed = 8;
  s.warp = false;
  Encoded enc = EncodeVideo(scene, cams, info, s);
  for (const auto& f : enc.frames) EXPECT_TRUE(!f.anchor && !f.warped && f.depth.empty());
  ExpectDecodesExactly(info, enc, 2);
}

TEST(VideoCoding, TheWarpAndItsDepthOnlyWhileTheCameraMovesFast) {
  Scene scene(Head());
  auto fast = Orbit(scene.bounds, 6, 72, 48);  // 12 degrees a frame
  auto slow = Orbit(scene.bounds, 6, 12, 48);  // 2 degrees a frame
  EXPECT_NEAR(codec::CameraMotionDegrees(fast[0], fast[1]), 24.0, 1.0);  // turn + eye shift
  EXPECT_LT(codec::CameraMotionDegrees(slow[0], slow[1]), 6.0);
  EXPECT_NEAR(codec::CameraMotionDegrees(fast[2], fast[2]), 0.0, 1e-5);
  codec::VideoSettings s;
  s.av1.cpuUsed = 8;
  s.anchorEvery = 3;
  for (const auto* path : {&fast, &slow}) {
    codec::VideoStreamInfo info = scene.Info((*path)[0]);
    Encoded enc = EncodeVideo(scene, *path, info, s);
    int warped = 0, anchors = 0;
    for (const auto& f : enc.frames) warped += f.warped, anchors += f.anchor;
    if (path == &fast) {
      EXPECT_EQ(anchors, 2);  // frame 1 (the first that moved: no reference yet) and frame 4
      EXPECT_EQ(warped, 4);   // frames 2 to 5
    } else {
      EXPECT_EQ(anchors + warped, 0);
    }
    ExpectDecodesExactly(info, enc, 2);
  }
}

// The default spacing of the likely rules (app::kLikelyAnchorEvery, 60): after the first anchor
// (frame 1, the first that moved) 59 frames in a row predict from the rebuilt depth of the frame
// before, a chain both sides must build alike, and the next anchor comes 60 frames later.
TEST(VideoCoding, ALongChainOfPredictedReferencesDecodesExactly) {
  Scene scene(Head());
  auto cams = Orbit(scene.bounds, 70, 840, 48);  // 12 degrees a frame, more than two turns
  codec::VideoStreamInfo info = Likely(scene.Info(cams[0]));
  codec::VideoSettings s;
  s.av1.cpuUsed = 8;
  s.anchorEvery = 60;
  Encoded enc = EncodeVideo(scene, cams, info, s);
  ASSERT_EQ(enc.frames.size(), cams.size());
  std::vector<uint32_t> anchors;
  int warped = 0;
  for (const auto& f : enc.frames) {
    if (f.anchor) anchors.push_back(f.frameIndex);
    warped += f.warped;
  }
  EXPECT_EQ(anchors, (std::vector<uint32_t>{1, 61}));  // frame 0 does not move: no warp yet
  EXPECT_EQ(warped, 68);                               // every frame after frame 1
  EXPECT_GT(enc.psnrMin, 30.0);
  ExpectDecodesExactly(info, enc, 2);
}

// R_M behind a counter of the pixels it renders.
class CountingRenderer : public ibr::ModelRenderer {
 public:
  explicit CountingRenderer(const ibr::ModelRenderer& r) : r_(r) {}
  void RenderFrame(Frame* f) const override {
    pixels += f->PixelCount();
    r_.RenderFrame(f);
  }
  void RenderPixels(std::span<const ibr::PixelRequest> p, Frame* f) const override {
    pixels += p.size();
    r_.RenderPixels(p, f);
  }
  ibr::Rgba8 background() const override { return r_.background(); }
  mutable uint64_t pixels = 0;

 private:
  const ibr::ModelRenderer& r_;
};

// The final-image source (`--source final-image`): the codec codes the paper's final image,
// an anchor its exact I-frame, so R_M renders a fraction of the pixels; the decoder still
// equals the encoder bit for bit, and the frames stay close to full renders.
TEST(VideoCoding, TheFinalImageSourceRendersOnlyThePapersRaysAndDecodesExactly) {
  Scene scene(Head());
  auto cams = Orbit(scene.bounds, 12, 36, 96);  // 3 degrees a frame
  codec::VideoStreamInfo info = Likely(scene.Info(cams[0]));
  codec::VideoSettings s;
  s.av1.cpuUsed = 8;
  s.anchorEvery = 5;
  s.warpMinDegrees = 0;
  ibr::EncoderSettings paper;
  paper.prediction = scene.Info(cams[0]).prediction;
  s.finalImageSource = paper;
  CountingRenderer counted(*scene.caster);
  auto enc = codec::VideoEncoder::Create(counted, info, s).value();
  CountingRenderer paperCounted(*scene.caster);  // the paper's encoder, given the same calls
  ibr::Encoder reference(paperCounted, scene.bounds, paper);
  Encoded out;
  double psnrMin = 1e9;
  for (const Camera& c : cams) {
    auto e = enc->Encode(c);
    ASSERT_TRUE(e.ok()) << e.status().ToString();
    ibr::EncodedFrame p = e->frame.anchor ? reference.EncodeIFrame(c) : reference.Encode(c);
    EXPECT_EQ(e->render.color, p.finalImage.color) << "frame " << e->frame.frameIndex;
    Frame full(c);
    scene.caster->RenderFrame(&full);
    psnrMin = std::min(psnrMin, ibr::Psnr(e->finalImage, full));
    out.frames.push_back(e->frame);
    out.finals.push_back(e->finalImage);
  }
  int anchors = 0;
  for (const auto& f : out.frames) anchors += f.anchor;
  EXPECT_EQ(anchors, 3);  // frames 0, 5, 10: exact I-frames, the rest the paper's predictions
  EXPECT_EQ(counted.pixels, paperCounted.pixels);  // its I-frames and residual rays, no more
  EXPECT_LT(counted.pixels, cams.size() * 96 * 96 * 3 / 4);  // against every frame rendered
  EXPECT_GT(psnrMin, 30.0);
  ExpectDecodesExactly(info, out, 2);
}

TEST(VideoCoding, ExtremesDecodeExactly) {
  Scene scene(Head());
  const ibr::Vec3 c = scene.bounds.Center();
  std::vector<std::vector<Camera>> paths = {
      // a camera that does not move
      {LookAt(c + ibr::Vec3(0, -300, 0), c, 64, 48), LookAt(c + ibr::Vec3(0, -300, 0), c, 64, 48),
       LookAt(c + ibr::Vec3(0, -300, 0), c, 64, 48), LookAt(c + ibr::Vec3(0, -300, 0), c, 64, 48)},
      Orbit(scene.bounds, 4, 720, 48),  // 180 degrees a frame
      // inside the volume; the epipole inside the image (a dolly along the view axis)
      {LookAt(c, c + ibr::Vec3(0, -10, 0), 48, 48, 90), LookAt(c, c + ibr::Vec3(3, -10, 1), 48, 48, 90),
       LookAt(c + ibr::Vec3(0, -400, 0), c, 48, 48), LookAt(c + ibr::Vec3(0, -330, 0), c, 48, 48)},
      // tiny and huge fields of view
      {LookAt(c + ibr::Vec3(0, -400, 0), c, 32, 32, 0.5), LookAt(c + ibr::Vec3(1, -400, 0), c, 32, 32, 0.5),
       LookAt(c + ibr::Vec3(0, -120, 0), c, 32, 32, 170), LookAt(c + ibr::Vec3(3, -120, 2), c, 32, 32, 170)}};
  for (size_t k = 0; k < paths.size(); ++k)
    for (int variant = 0; variant < 3; ++variant) {  // exact rules, likely, likely + final image
      codec::VideoStreamInfo info = scene.Info(paths[k][0]);
      if (variant > 0) info = Likely(info);
      codec::VideoSettings s;
      s.av1.cpuUsed = 8;
      s.anchorEvery = 2;
      s.warpMinDegrees = 0;
      if (variant == 2) {
        s.finalImageSource.emplace();
        s.finalImageSource->prediction = scene.Info(paths[k][0]).prediction;
      }
      Encoded enc = EncodeVideo(scene, paths[k], info, s);
      ASSERT_EQ(enc.frames.size(), paths[k].size()) << k;
      ExpectDecodesExactly(info, enc, 2);
    }
}

// The likely rules guess where R_I cannot be certain: on an orbit at 12 degrees a frame, the
// warp of each frame's previous full render (exact colour and depth) leaves no silhouette-guard
// pixel, fewer possible hits, and is closer to the frame than the exact rules' warp.
TEST(VideoCoding, TheLikelyWarpIsCloserThanTheExactOne) {
  Scene scene(Head());
  auto cams = Orbit(scene.bounds, 6, 72, 96);
  const codec::VideoStreamInfo exact = scene.Info(cams[0]), likely = Likely(exact);
  double psnr[2] = {0, 0};
  uint64_t possible[2] = {0, 0};
  for (size_t i = 1; i < cams.size(); ++i) {
    Frame before(cams[i - 1]), now(cams[i]);
    scene.caster->RenderFrame(&before);
    scene.caster->RenderFrame(&now);
    ibr::NormalizeIFrame(&before, exact.depthQuantum);
    const std::vector<uint8_t> previous = ibr::RgbBytes(before);
    for (int k = 0; k < 2; ++k) {
      const codec::VideoStreamInfo& info = k ? likely : exact;
      codec::Warp w = codec::WarpPicture(before, cams[i], previous, info.bounds, info.prediction);
      psnr[k] += ibr::Psnr(codec::FrameFromRgb(cams[i], w.rgb), now);
      possible[k] += w.possibleAt.size();
      ibr::ImageBasedRenderer ri(before, info.bounds, info.prediction);
      ibr::ExtractedImage e(cams[i]);
      ri.Extract(&e);
      const auto guard = std::count(e.rules.begin(), e.rules.end(), ibr::PossibleHitRule::kGuard);
      if (k == 1) {
        EXPECT_EQ(guard, 0) << i;
      }
      if (k == 0 && i == 1) {
        EXPECT_GT(guard, 0);  // the exact rules need the guard here
      }
    }
  }
  EXPECT_LT(possible[1], possible[0] / 2);
  // On this phantom the gain is small (0.1 dB a frame; 4 % of the bits on ch2 at 512x512,
  // docs/benchmarks.md): the test asks for closer, not for how much.
  EXPECT_GT(psnr[1], psnr[0]) << psnr[1] << " vs " << psnr[0];
}

// The video coding's META travels deflated (ZMET); a length that lies, a cut or stray byte is
// damage.
TEST(VideoCoding, CompressedMetaRoundTripsAndRefusesDamage) {
  const std::string json = R"({"transferFunction":{"name":"mr-skin","opacity":[[0,0],[1,1]]}})";
  const std::vector<uint8_t> bytes = codec::EncodeCompressedMeta(json);
  EXPECT_EQ(codec::ParseCompressedMeta(bytes).value(), json);
  std::vector<uint8_t> lies = bytes, cut = bytes, stray = bytes, huge = bytes;
  lies[0] ^= 1;
  cut.pop_back();
  stray.push_back(0);
  huge[2] = 0x20;  // 2 MiB
  for (const auto& bad : {lies, cut, stray, huge})
    EXPECT_EQ(codec::ParseCompressedMeta(bad).status().code(), ibr::StatusCode::kCorrupt);
  EXPECT_FALSE(codec::ParseCompressedMeta(std::vector<uint8_t>{1, 2}).ok());
}

// VIDC's fifth byte carries the warp's rules; a four-byte VIDC (every archive before them) is
// the exact rules; a fifth byte of zero or with unknown bits is refused.
TEST(VideoCoding, TheWarpRulesTravelInVidc) {
  codec::ArchiveHeader h;
  h.coding = codec::Coding::kVideo;
  for (bool guard : {false, true})
    for (bool colour : {false, true}) {
      h.warpWithoutGuard = !guard, h.backgroundFromColour = colour;
      const std::vector<uint8_t> bytes = codec::EncodeVideoCodingPayload(h);
      EXPECT_EQ(bytes.size(), guard && !colour ? 4u : 5u);
      codec::ArchiveHeader back;
      ASSERT_TRUE(codec::ParseVideoCodingPayload(bytes, &back).ok());
      EXPECT_EQ(back.warpWithoutGuard, !guard);
      EXPECT_EQ(back.backgroundFromColour, colour);
      EXPECT_EQ(back.Video().prediction.silhouetteGuard, guard);
    }
  std::vector<uint8_t> bytes = codec::EncodeVideoCodingPayload(h);
  codec::ArchiveHeader back;
  for (uint8_t bad : {0, 4, 128}) {
    bytes.back() = bad;
    EXPECT_EQ(codec::ParseVideoCodingPayload(bytes, &back).code(), ibr::StatusCode::kCorrupt);
  }
  // The sixth byte, the frame layout: 1 lean (the fifth then written even when 0), 2 lean with
  // short frame chunks and bare units; 0 or 3 refused.
  h.warpWithoutGuard = false, h.backgroundFromColour = false, h.leanFrames = true;
  for (bool shortFrames : {true, false}) {
    h.shortFrames = shortFrames;
    bytes = codec::EncodeVideoCodingPayload(h);
    ASSERT_EQ(bytes.size(), 6u);
    EXPECT_EQ(bytes.back(), shortFrames ? 2 : 1);
    ASSERT_TRUE(codec::ParseVideoCodingPayload(bytes, &back).ok());
    EXPECT_TRUE(back.leanFrames);
    EXPECT_EQ(back.shortFrames, shortFrames);
    EXPECT_TRUE(back.Video().leanFrames);
    EXPECT_EQ(back.Video().bareUnits, shortFrames);
  }
  for (uint8_t bad : {0, 3}) {
    bytes.back() = bad;
    EXPECT_FALSE(codec::ParseVideoCodingPayload(bytes, &back).ok());
  }
  bytes.push_back(1);
  EXPECT_FALSE(codec::ParseVideoCodingPayload(bytes, &back).ok());
}

// The frame layouts: the one before 2026-12-24, the lean one, and the lean one with short frame
// chunks and bare units (`ibrac encode` writes it since 2026-12-24, evening).
class ArchiveV2 : public testing::TestWithParam<int> {};
INSTANTIATE_TEST_SUITE_P(VideoCoding, ArchiveV2, testing::Values(0, 1, 2));

TEST_P(ArchiveV2, RandomAccessTruncationAndDamage) {
  Scene scene(Head());
  auto cams = Orbit(scene.bounds, 9, 90, 64);
  codec::ArchiveHeader h = scene.VideoHeader(64);
  h.leanFrames = GetParam() >= 1;
  h.shortFrames = GetParam() == 2;
  h.metaJson = R"({"light":"scene","sampleDistance":0.5,"source":"head phantom"})";
  codec::VideoSettings s;
  s.av1.cpuUsed = 8;
  s.anchorEvery = 3;
  Encoded enc = EncodeVideo(scene, cams, h.Video(), s);
  const std::string path = TestDir() + "/v2" + std::to_string(GetParam()) + ".ibrac";
  {
    auto w = codec::ArchiveWriter::Create(path, h).value();
    for (const auto& f : enc.frames) ASSERT_TRUE(w->AddVideoFrame(f).ok());
    ASSERT_FALSE(w->AddPredicted(0, 0, enc.finals[0], {}, {}, 0).ok());  // not in a v2 archive
    ASSERT_TRUE(w->Finish().ok());
  }
  auto reader = codec::ArchiveReader::Open(path).value();
  ASSERT_TRUE(reader->complete()) << reader->damage().ToString();
  EXPECT_EQ(reader->header().coding, codec::Coding::kVideo);
  EXPECT_EQ(reader->header().leanFrames, GetParam() >= 1);
  EXPECT_EQ(reader->header().shortFrames, GetParam() == 2);
  for (size_t k = 0; k < enc.frames.size(); ++k)  // stored bare or not, the unit reads back whole
    EXPECT_EQ(reader->frame(k).video.unit, enc.frames[k].unit) << k;
  EXPECT_EQ(reader->header().metaJson, h.metaJson);  // through ZMET
  codec::ArchiveDecoder dec(*reader);
  for (size_t k : {7, 3, 4, 8, 0, 5}) {
    auto f = dec.DecodeFrame(k);
    ASSERT_TRUE(f.ok()) << k << ": " << f.status().ToString();
    EXPECT_EQ(f->color, enc.finals[k].color) << k;
  }
  // Truncated inside frame 6: frames 0..5 intact, the damage reported.
  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
  const std::string cut = TestDir() + "/cut" + std::to_string(GetParam()) + ".ibrac";
  std::ofstream(cut, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(reader->frame(6).chunkOffset + 40));
  auto partial = codec::ArchiveReader::Open(cut).value();
  EXPECT_EQ(partial->frameCount(), 6u);
  EXPECT_FALSE(partial->damage().ok());
  codec::ArchiveDecoder pdec(*partial);
  for (size_t k = 0; k < 6; ++k) EXPECT_EQ(pdec.DecodeFrame(k).value().color, enc.finals[k].color);
  // A flipped byte inside frame 4's AV1 unit (its chunk ends with the unit, the depth's length
  // and depth, and the CRC): the CRC catches it, the frames before it are kept.
  std::vector<char> flipped = bytes;
  const codec::StoredFrame& f4 = reader->frame(4);
  ASSERT_GT(f4.video.unit.size(), 10u);
  const size_t at = f4.chunkOffset + f4.chunkBytes - 4 - f4.video.depth.size() - 4 - 10;
  flipped[at] = static_cast<char>(flipped[at] ^ 0x5a);
  const std::string bad = TestDir() + "/flipped" + std::to_string(GetParam()) + ".ibrac";
  std::ofstream(bad, std::ios::binary).write(flipped.data(), static_cast<std::streamsize>(flipped.size()));
  auto damaged = codec::ArchiveReader::Open(bad).value();
  EXPECT_LT(damaged->frameCount(), 9u);  // the CRC catches it: frames before it kept
  EXPECT_EQ(damaged->frameCount(), 4u);
}

// A frame's camera travels as its change from the previous frame's, exactly (issue 12: the
// 176-byte camera was a third of a low-rate frame); the parser needs that previous camera.
// The error-bounded video coding (`--coding video --max-error E`): AV1 at a coarse quantizer,
// then the error-bounded layer (a CORR chunk after each VFRM). Random access through the archive
// shows frames within E of the full render in every channel, bit for bit the encoder's
// corrected images, where AV1 alone was further off; the references stay AV1's own (a decoder
// that ignores the layer still decodes every frame with its checksum).
TEST(VideoCoding, TheErrorBoundHoldsOnEveryFrameAClientShows) {
  Scene scene(Head());
  auto cams = Orbit(scene.bounds, 8, 80, 64);
  codec::ArchiveHeader h = scene.VideoHeader(64);
  h.leanFrames = h.shortFrames = true;
  codec::VideoSettings s;
  s.av1.cpuUsed = 8;
  s.av1.quantizer = 40;
  s.anchorEvery = 3;
  s.maxError = 4;
  auto enc = codec::VideoEncoder::Create(*scene.caster, h.Video(), s).value();
  std::vector<codec::EncodedVideoFrame> coded;
  for (const Camera& c : cams) coded.push_back(enc->Encode(c).value());
  const std::string path = TestDir() + "/bounded.ibrac";
  {
    auto w = codec::ArchiveWriter::Create(path, h).value();
    for (const auto& e : coded) {
      ASSERT_TRUE(e.correction.has_value());
      ASSERT_TRUE(w->AddVideoFrame(e.frame).ok());
      ASSERT_TRUE(w->AddCorrection(e.frame.frameIndex, *e.correction).ok());
      EXPECT_FALSE(w->AddCorrection(e.frame.frameIndex, *e.correction).ok()) << "twice";
    }
    EXPECT_FALSE(w->AddCorrection(3, *coded[3].correction).ok()) << "not after its frame";
    ASSERT_TRUE(w->Finish().ok());
  }
  auto reader = codec::ArchiveReader::Open(path).value();
  ASSERT_TRUE(reader->complete()) << reader->damage().ToString();
  codec::ArchiveDecoder dec(*reader);
  auto plain = codec::VideoDecoder::Create(h.Video()).value();
  int worstUncorrected = 0;
  uint64_t corrected = 0;
  for (size_t k : {5, 6, 0, 1, 2, 3, 4, 7}) {
    auto f = dec.DecodeFrame(k);
    ASSERT_TRUE(f.ok()) << k << ": " << f.status().ToString();
    EXPECT_EQ(f->color, coded[k].finalImage.color) << k;
    for (size_t p = 0; p < f->PixelCount(); ++p) {
      const ibr::Rgba8 a = f->color[p], b = coded[k].render.color[p];
      ASSERT_LE(std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)}), 4)
          << "frame " << k << " pixel " << p;
    }
    corrected += reader->frame(k).correction.pixels;
  }
  for (size_t k = 0; k < coded.size(); ++k) {  // without the layer: AV1's frames, further off
    auto f = plain->Decode(reader->frame(k).video);
    ASSERT_TRUE(f.ok()) << k << ": " << f.status().ToString();
    for (size_t p = 0; p < f->PixelCount(); ++p) {
      const ibr::Rgba8 a = f->color[p], b = coded[k].render.color[p];
      worstUncorrected = std::max(
          {worstUncorrected, std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
    }
  }
  EXPECT_GT(worstUncorrected, 4);
  EXPECT_GT(corrected, 0u);
  // Streamed (protocol 4's VCOR): the frame and its layer in one message, read back whole; a
  // cut message and a correction of another frame are refused.
  for (size_t k = 0; k < coded.size(); ++k) {
    const std::vector<uint8_t> vfrm = codec::EncodeVideoPayload(coded[k].frame);
    const std::vector<uint8_t> vcor =
        codec::EncodeBoundedVideoPayload(vfrm, coded[k].frame.frameIndex, *coded[k].correction);
    auto stored = codec::ParseBoundedVideoFramePayload(vcor, 64, 64, {});
    ASSERT_TRUE(stored.ok()) << k << ": " << stored.status().ToString();
    EXPECT_TRUE(stored->corrected);
    EXPECT_EQ(stored->correction.checksum, coded[k].correction->checksum);
    EXPECT_EQ(stored->video.unit, coded[k].frame.unit);
    EXPECT_FALSE(
        codec::ParseBoundedVideoFramePayload(std::span(vcor).first(vcor.size() - 1), 64, 64, {})
            .ok());
    const auto other =
        codec::EncodeBoundedVideoPayload(vfrm, coded[k].frame.frameIndex + 1, *coded[k].correction);
    EXPECT_FALSE(codec::ParseBoundedVideoFramePayload(other, 64, 64, {}).ok());
  }
  s.finalImageSource.emplace();  // the bound is against the full render
  EXPECT_FALSE(codec::VideoEncoder::Create(*scene.caster, h.Video(), s).ok());
}

TEST(VideoCoding, CameraChangeIsExactAndNeedsThePreviousCamera) {
  Scene scene(Head());
  auto cams = Orbit(scene.bounds, 3, 30, 64);
  ibr::CameraPose zoomed = cams[1].pose();
  zoomed.eye = zoomed.target + (zoomed.eye - zoomed.target) * 0.9;  // eye and basis may change
  const Camera moved = Camera::FromPose(zoomed).value();
  for (const auto& [cam, prev, most] :
       {std::tuple{cams[1], cams[0], 4 + 21 * 8}, {cams[1], cams[1], 4}, {moved, cams[1], 4 + 12 * 8}}) {
    codec::ByteWriter w;
    codec::WriteCameraDelta(cam, prev, &w);
    EXPECT_LE(w.bytes().size(), static_cast<size_t>(most));
    codec::ByteReader r(w.bytes());
    auto back = codec::ReadCameraDelta(&r, prev);
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_EQ(r.remaining(), 0u);
    EXPECT_EQ(CameraBytes(cam), CameraBytes(*back));  // every double, bit for bit
  }
  codec::VideoFrame f;
  f.frameIndex = 1, f.camera = cams[1], f.unit = {1, 2, 3};
  const std::vector<uint8_t> full = codec::EncodeVideoPayload(f);
  const std::vector<uint8_t> change = codec::EncodeVideoPayload(f, After(cams[0]));
  EXPECT_LT(change.size(), full.size());
  EXPECT_FALSE(codec::ParseVideoPayload(change, 64, 64).ok());  // no previous camera
  auto parsed = codec::ParseVideoPayload(change, 64, 64, After(cams[0]));
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  EXPECT_EQ(codec::EncodeVideoPayload(*parsed), full);
  EXPECT_TRUE(
      codec::ParseVideoPayload(full, 64, 64, After(cams[0])).ok());  // a full camera still reads
  f.key = true;
  EXPECT_EQ(codec::EncodeVideoPayload(f, After(cams[0])).size(),
            full.size());  // key frames stand alone
  std::vector<uint8_t> badMask = change;
  badMask[4 + 1 + 1] = 0x80;  // a pose-change mask bit past the 11 fields
  EXPECT_FALSE(codec::ParseVideoPayload(badMask, 64, 64, After(cams[0])).ok());
}

// The lean layout (VIDC frame layout 1): the frame index only where it does not follow the
// previous frame's (and on key frames), no length for the last field; it reads back to the
// same frame, and only with the context it was written in.
TEST(VideoCoding, LeanFramesOmitTheImpliedIndexAndTheLastLength) {
  Scene scene(Head());
  auto cams = Orbit(scene.bounds, 3, 30, 64);
  codec::VideoFrame f;
  f.frameIndex = 8, f.camera = cams[1], f.unit = std::vector<uint8_t>(300, 7), f.checksum = 99;
  const codec::VideoPayloadContext lean{true, &cams[0], 7}, old{false, &cams[0], 7};
  const std::vector<uint8_t> a = codec::EncodeVideoPayload(f, lean),
                             b = codec::EncodeVideoPayload(f, old);
  EXPECT_EQ(a.size() + 4 + 2, b.size());  // the index and the unit's two-byte length
  auto back = codec::ParseVideoPayload(a, 64, 64, lean);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->frameIndex, 8u);
  EXPECT_EQ(back->unit, f.unit);
  EXPECT_EQ(codec::EncodeVideoPayload(*back, old), b);
  EXPECT_FALSE(codec::ParseVideoPayload(a, 64, 64, old).ok());                 // the other layout
  EXPECT_FALSE(codec::ParseVideoPayload(a, 64, 64, {true, nullptr, 7}).ok());  // no previous
  // An index that does not follow, a key frame, an anchor: the index or a length is written.
  for (const auto& [index, key, anchor] :
       {std::tuple{20u, false, false}, {8u, true, false}, {8u, false, true}}) {
    codec::VideoFrame g = f;
    g.frameIndex = index, g.key = key, g.anchor = anchor;
    if (anchor) g.depth = {1, 2, 3};
    auto parsed = codec::ParseVideoPayload(codec::EncodeVideoPayload(g, lean), 64, 64, lean);
    ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
    EXPECT_EQ(parsed->frameIndex, index);
    EXPECT_EQ(parsed->key, key);
    EXPECT_EQ(parsed->unit, g.unit);
    EXPECT_EQ(parsed->depth, g.depth);
  }
  std::vector<uint8_t> cut = a;
  cut.resize(a.size() - f.unit.size());  // the unit gone: damage, not an empty unit
  EXPECT_FALSE(codec::ParseVideoPayload(cut, 64, 64, lean).ok());
  std::vector<uint8_t> loose = a;
  loose[0] &= ~16;  // the lean layout's lengths are LEB128's
  EXPECT_FALSE(codec::ParseVideoPayload(loose, 64, 64, lean).ok());
}

// A bare unit (VIDC frame layout 2) leaves out the temporal delimiter and the last OBU's size,
// and comes back byte for byte; what cannot come back so (no delimiter first, a size not in its
// shortest form) is not made bare, and a damaged bare unit is refused, never misread.
TEST(VideoCoding, ABareUnitComesBackWholeOrIsNotMadeBare) {
  // A delimiter, a sequence header (type 1) of 3 bytes, a frame (type 6) of 200 bytes.
  std::vector<uint8_t> unit = {0x12, 0x00, 0x0a, 0x03, 1, 2, 3, 0x32, 0xc8, 0x01};
  for (int i = 0; i < 200; ++i) unit.push_back(static_cast<uint8_t>(i));
  auto bare = codec::BareAv1Unit(unit);
  ASSERT_TRUE(bare.has_value());
  EXPECT_EQ(bare->size(), unit.size() - 4);  // the delimiter and the frame's 2-byte size
  EXPECT_EQ((*bare)[5], 0x30);               // the frame's header, its size flag cleared
  EXPECT_EQ(codec::FullAv1Unit(*bare).value(), unit);
  std::vector<uint8_t> loose = unit;  // the frame's size as 3 bytes: not its shortest form
  loose[9] = 0x81, loose.insert(loose.begin() + 10, 0x00);
  EXPECT_FALSE(codec::BareAv1Unit(loose).has_value());
  EXPECT_FALSE(codec::BareAv1Unit(std::span(unit).subspan(2)).has_value());  // no delimiter
  std::vector<uint8_t> cut = unit;
  cut.pop_back();  // the frame's size past the end
  EXPECT_FALSE(codec::BareAv1Unit(cut).has_value());
  // Damaged bare units: no OBU without a size, a forbidden bit, a size past the end, nothing.
  const std::vector<uint8_t> sized = {0x0a, 0x01, 7}, past = {0x0a, 0x05, 1, 2};
  std::vector<uint8_t> forbidden = *bare;
  forbidden[0] |= 0x80;
  for (const auto& b : {sized, forbidden, past, std::vector<uint8_t>{}})
    EXPECT_EQ(codec::FullAv1Unit(b).status().code(), ibr::StatusCode::kCorrupt);
  // In a frame: flag bit 7 says which form travels; only layout 2's context accepts it.
  Scene scene(Head());
  auto cams = Orbit(scene.bounds, 2, 30, 64);
  codec::VideoFrame f;
  f.frameIndex = 1, f.camera = cams[1], f.checksum = 5;
  const codec::VideoPayloadContext bareContext{true, &cams[0], 0, true}, lean{true, &cams[0], 0};
  for (const auto& u : {unit, loose}) {
    f.unit = u;
    const std::vector<uint8_t> a = codec::EncodeVideoPayload(f, bareContext),
                               b = codec::EncodeVideoPayload(f, lean);
    EXPECT_EQ(a.size() + (u == unit ? 4 : 0), b.size());
    EXPECT_EQ((a[0] & 0x80) != 0, u == unit);
    EXPECT_EQ(codec::ParseVideoPayload(a, 64, 64, bareContext).value().unit, u);
    EXPECT_EQ(codec::ParseVideoPayload(b, 64, 64, bareContext).value().unit, u);
    EXPECT_EQ(codec::ParseVideoPayload(a, 64, 64, lean).ok(), u != unit);  // bit 7 refused
  }
}

// Layout 2's META deflates against a fixed dictionary of the presets and META's keys: a
// preset's META to well under the plain stream; both read back; another dictionary, a wrong
// length or trailing bytes are refused.
TEST(VideoCoding, TheMetaDeflatesAgainstItsDictionary) {
  const std::string json =
      R"({"light":"scene","sampleDistance":0.25,"source":"inia19-t1-brain.nii.gz",)"
      R"("transferFunction":{"color":[[0.0,0.55,0.35,0.3],[0.26,0.93,0.72,0.62],[1.0,1.0,0.92,)"
      R"(0.85]],"ibrac_tf":1,"name":"mr-skin","opacity":[[0.0,0.0],[0.16,0.0],[0.26,0.6],[1.0,)"
      R"(0.8]],"opacityUnitDistance":1.0,"shading":{"ambient":0.25,"diffuse":0.75,"enabled":)"
      R"(true,"specular":0.0,"specularPower":16.0},"units":"fraction"},"volumeFingerprint":)"
      R"(14694260211404146959})";
  const std::vector<uint8_t> plain = codec::EncodeCompressedMeta(json),
                             dict = codec::EncodeCompressedMeta(json, true);
  EXPECT_LT(dict.size() * 2, plain.size()) << dict.size() << " " << plain.size();
  for (const auto& p : {plain, dict}) EXPECT_EQ(codec::ParseCompressedMeta(p).value(), json);
  const std::string other = "another dictionary";
  const std::span text(reinterpret_cast<const uint8_t*>(json.data()), json.size());
  std::vector<uint8_t> foreign = {dict.begin(), dict.begin() + 4};
  const auto stream = codec::DeflateWithDictionary(
      text, std::span(reinterpret_cast<const uint8_t*>(other.data()), other.size()));
  foreign.insert(foreign.end(), stream.begin(), stream.end());
  std::vector<uint8_t> longer = dict, trailing = dict;
  longer[0] += 1;
  trailing.push_back(0);
  for (const auto& bad : {foreign, longer, trailing})
    EXPECT_EQ(codec::ParseCompressedMeta(bad).status().code(), ibr::StatusCode::kCorrupt);
}

// Layout 2 against layout 1 on the same frames: every frame's chunk is 5 bytes shorter (1-byte
// tag and LEB128 length for type and u32 length) and its unit bare, the frames decode the same.
TEST(VideoCoding, ShortFrameChunksSaveTheirBytesAndDecodeTheSame) {
  Scene scene(Head());
  auto cams = Orbit(scene.bounds, 5, 60, 64);
  codec::ArchiveHeader h = scene.VideoHeader(64);
  h.leanFrames = true;
  codec::VideoSettings s;
  s.av1.cpuUsed = 8;
  Encoded enc = EncodeVideo(scene, cams, h.Video(), s);
  std::vector<std::unique_ptr<codec::ArchiveReader>> readers;
  const std::string dir = TestDir();
  for (bool shortFrames : {false, true}) {
    h.shortFrames = shortFrames;
    const std::string path = dir + "/short" + std::to_string(shortFrames) + ".ibrac";
    auto w = codec::ArchiveWriter::Create(path, h).value();
    for (const auto& f : enc.frames) ASSERT_TRUE(w->AddVideoFrame(f).ok());
    ASSERT_TRUE(w->Finish().ok());
    readers.push_back(codec::ArchiveReader::Open(path).value());
    ASSERT_TRUE(readers.back()->complete()) << readers.back()->damage().ToString();
  }
  ASSERT_EQ(readers[1]->frameCount(), enc.frames.size());
  codec::ArchiveDecoder decoder(*readers[1]);
  for (size_t k = 0; k < enc.frames.size(); ++k) {
    const auto bare = codec::BareAv1Unit(enc.frames[k].unit);
    ASSERT_TRUE(bare.has_value()) << k;  // libaom's units can all be made bare
    const uint64_t saved = readers[0]->frame(k).chunkBytes - readers[1]->frame(k).chunkBytes;
    const bool longLength = readers[1]->frame(k).chunkBytes > 128 + 6;
    EXPECT_EQ(saved, (longLength ? 5u : 6u) + enc.frames[k].unit.size() - bare->size()) << k;
    EXPECT_EQ(decoder.DecodeFrame(k).value().color, enc.finals[k].color) << k;
  }
  // A short chunk's damaged length: the frames before it are kept, the damage reported.
  std::ifstream in(dir + "/short1.ibrac", std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
  ASSERT_GT(bytes.size(), readers[1]->frame(3).chunkOffset + 1);
  bytes[readers[1]->frame(3).chunkOffset + 1] ^= 0x01;
  auto damaged = codec::ArchiveReader::FromBytes(
      std::span(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()), "damaged");
  ASSERT_TRUE(damaged.ok());
  EXPECT_EQ((*damaged)->frameCount(), 3u);
  EXPECT_FALSE((*damaged)->damage().ok());
}

// In the lean layout a key frame's camera is a pose change from a fixed origin camera (eye at the
// origin, 90 degrees, the stream's size, which the header gives): exact, a third of the whole
// camera's bytes with binary32 poses; the flag is refused on a key frame of the older layout.
TEST(VideoCoding, ALeanKeyFrameSendsItsCameraAsAPoseChange) {
  Scene scene(Head());
  auto cams = Orbit(scene.bounds, 3, 30, 64);
  codec::VideoFrame f;
  f.frameIndex = 0, f.key = true, f.unit = std::vector<uint8_t>(50, 7), f.checksum = 99;
  for (bool binary32 : {true, false}) {
    f.camera = binary32 ? Camera::FromPose(codec::Binary32Pose(cams[1].pose())).value() : cams[1];
    const codec::VideoPayloadContext lean{true, nullptr, 0}, old{false, nullptr, 0};
    const std::vector<uint8_t> a = codec::EncodeVideoPayload(f, lean),
                               b = codec::EncodeVideoPayload(f, old);
    EXPECT_EQ(a[0] & 32, 32);  // the pose-change flag
    // The whole camera is 176 bytes; the pose change 2 + 9 x 4 + 2 x 8 (binary32) or 2 + 11 x 8.
    EXPECT_LE(a.size() + (binary32 ? 120u : 84u), b.size()) << binary32;
    auto back = codec::ParseVideoPayload(a, 64, 64, lean);
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_EQ(CameraBytes(back->camera), CameraBytes(f.camera));
    EXPECT_TRUE(back->key);
    EXPECT_EQ(back->unit, f.unit);
    EXPECT_FALSE(codec::ParseVideoPayload(a, 64, 64, old).ok());  // the other layout
    std::vector<uint8_t> whole = a;
    whole[0] &= ~32;  // read as a whole camera: too short, refused
    EXPECT_FALSE(codec::ParseVideoPayload(whole, 64, 64, lean).ok());
  }
}

// The video encoders' cameras have binary32 eye, target and up, so their pose changes travel in
// 4 bytes a value (mask bit 15), exactly; the rounding moves the eye by far less than a voxel.
TEST(VideoCoding, Binary32PosesTravelInFourBytesAValue) {
  Scene scene(Head());
  auto cams = Orbit(scene.bounds, 3, 30, 64);
  auto rounded = [](const Camera& c) {
    return Camera::FromPose(codec::Binary32Pose(c.pose())).value();
  };
  const Camera a = rounded(cams[0]), b = rounded(cams[1]);
  EXPECT_LT(ibr::Length(b.pose().eye - cams[1].pose().eye), 1e-4);
  EXPECT_NE(b.pose().eye.x, cams[1].pose().eye.x);  // the orbit's doubles were not binary32
  EXPECT_EQ(rounded(b).pose().eye.x, b.pose().eye.x);  // idempotent
  codec::ByteWriter w, wide;
  ASSERT_TRUE(codec::WritePoseChange(b, a, &w));
  ASSERT_TRUE(codec::WritePoseChange(cams[1], cams[0], &wide));
  EXPECT_LE(w.bytes().size(), 2u + 3 * 4);
  EXPECT_EQ(w.bytes()[1] & 0x80, 0x80);
  EXPECT_EQ(wide.bytes()[1] & 0x80, 0);  // doubles that are not binary32 stay f64
  EXPECT_EQ(w.bytes().size() - 2, (wide.bytes().size() - 2) / 2);
  codec::ByteReader r(w.bytes());
  auto back = codec::ReadPoseChange(&r, a);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(CameraBytes(b), CameraBytes(*back));  // every double, bit for bit
  // Bit 15 with no eye, target or up value, and bit 14, are damage.
  for (const std::vector<uint8_t>& bad :
       {std::vector<uint8_t>{0x00, 0x80}, std::vector<uint8_t>{0x01, 0x40, 0, 0, 0, 0}}) {
    codec::ByteReader rb(bad);
    EXPECT_FALSE(codec::ReadPoseChange(&rb, a).ok());
  }
}

// Given the three frames before it (VIDC frame layout 2), a pose change travels as its
// differences from uniform motion on a circle or a line: a few bytes for an elevated orbit, an
// orbit about a tilted axis (the up vector turning too) and a zoom, exactly; a jump keeps the
// plain form; without the history, or with another one, the bytes do not read as the camera.
TEST(VideoCoding, APoseChangeIsPredictedFromTheThreeFramesBefore) {
  auto rounded = [](ibr::CameraPose p) { return Camera::FromPose(codec::Binary32Pose(p)).value(); };
  const ibr::Vec3 target{3.25, -2.5, 5.0};
  auto path = [&](int kind, int k) {
    ibr::CameraPose p;
    p.target = target, p.up = {0, 0, 1}, p.fovYDegrees = 30, p.width = p.height = 64;
    const double a = 0.17 * k, c = std::cos(a), s = std::sin(a);
    if (kind == 0) p.eye = target + ibr::Vec3{120 * c, 120 * s, 40};  // elevated orbit about z
    if (kind == 1) {  // about the axis (1, 1, 1) / sqrt(3): Rodrigues' rotation of eye and up
      const ibr::Vec3 n = ibr::Vec3{1, 1, 1} * (1 / std::sqrt(3.0));
      auto turn = [&](ibr::Vec3 v) {
        return v * c + ibr::Cross(n, v) * s + n * (ibr::Dot(n, v) * (1 - c));
      };
      p.eye = target + turn({150, -20, 0}), p.up = turn({0, 0, 1});
    }
    if (kind == 2) p.eye = target + ibr::Vec3{0, -200, 30} * (1 - 0.05 * k);  // a zoom
    return rounded(p);
  };
  for (int kind = 0; kind < 3; ++kind) {
    std::vector<Camera> cams;
    for (int k = 0; k < 8; ++k) cams.push_back(path(kind, k));
    for (int k = 3; k < 8; ++k) {
      const codec::PoseHistory earlier{&cams[k - 2], &cams[k - 3]};
      codec::ByteWriter predicted, plain;
      ASSERT_TRUE(codec::WritePoseChange(cams[k], cams[k - 1], &predicted, earlier));
      ASSERT_TRUE(codec::WritePoseChange(cams[k], cams[k - 1], &plain));
      const int values = __builtin_popcount(plain.bytes()[0] | (plain.bytes()[1] & 0x07) << 8);
      EXPECT_EQ(predicted.bytes()[1] & 0x40, 0x40) << kind << " " << k;
      EXPECT_LE(predicted.bytes().size(), 2u + 2 * values) << kind << " " << k;  // was 4 each
      EXPECT_EQ(plain.bytes().size(), 2u + 4 * values);
      codec::ByteReader r(predicted.bytes());
      auto back = codec::ReadPoseChange(&r, cams[k - 1], earlier);
      ASSERT_TRUE(back.ok()) << back.status().ToString();
      EXPECT_EQ(CameraBytes(*back), CameraBytes(cams[k])) << kind << " " << k;
      codec::ByteReader none(predicted.bytes()), other(predicted.bytes());
      EXPECT_EQ(codec::ReadPoseChange(&none, cams[k - 1]).status().code(),
                ibr::StatusCode::kCorrupt);
      auto swapped = codec::ReadPoseChange(&other, cams[k - 1], {&cams[k - 3], &cams[k - 2]});
      EXPECT_TRUE(!swapped.ok() || CameraBytes(*swapped) != CameraBytes(cams[k]));
    }
  }
  // A jump: the prediction is no shorter, so the plain form travels.
  const Camera a = path(0, 0), b = path(0, 1), c = path(0, 2), far = path(1, 5);
  codec::ByteWriter jump, plain;
  ASSERT_TRUE(codec::WritePoseChange(far, c, &jump, {&b, &a}));
  ASSERT_TRUE(codec::WritePoseChange(far, c, &plain));
  EXPECT_EQ(jump.bytes(), plain.bytes());
}

// A camera FromPose built travels as its pose change (the basis rebuilt by IEEE operations
// alone): an orbit step in a plane is 2 + 2 x 8 bytes where the 21-double change took 4 + 9 x 8.
// A camera whose basis is not FromPose's falls back to the 21-double change; a payload written
// before the compact fields (u32 lengths, a depth length on every frame) still reads.
TEST(VideoCoding, PoseChangeIsExactAndFallsBackWhenTheBasisIsNotRebuilt) {
  Scene scene(Head());
  auto cams = Orbit(scene.bounds, 3, 30, 64);
  ibr::CameraPose zoomed = cams[1].pose();
  zoomed.fovYDegrees = 20;
  for (const auto& [cam, prev, most] : {std::tuple{cams[1], cams[0], 2 + 3 * 8},
                                        {cams[1], cams[1], 2},
                                        {Camera::FromPose(zoomed).value(), cams[1], 2 + 2 * 8}}) {
    codec::ByteWriter w;
    ASSERT_TRUE(codec::WritePoseChange(cam, prev, &w));
    EXPECT_LE(w.bytes().size(), static_cast<size_t>(most));
    codec::ByteReader r(w.bytes());
    auto back = codec::ReadPoseChange(&r, prev);
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_EQ(CameraBytes(cam), CameraBytes(*back));  // every double, bit for bit
  }
  // One ulp off in the basis: still a valid camera, but not the one the pose rebuilds.
  ibr::Vec3 forward = cams[1].forward();
  forward.x = std::nextafter(forward.x, 2.0);
  const Camera odd = Camera::FromExact(cams[1].pose(), forward, cams[1].right(), cams[1].up(),
                                       cams[1].tanHalfFovY(), cams[1].tanHalfFovX())
                         .value();
  codec::ByteWriter none;
  EXPECT_FALSE(codec::WritePoseChange(odd, cams[0], &none));
  EXPECT_TRUE(none.bytes().empty());
  codec::VideoFrame f;
  f.frameIndex = 1, f.camera = odd, f.unit = {1, 2, 3};
  auto parsed = codec::ParseVideoPayload(codec::EncodeVideoPayload(f, After(cams[0])), 64, 64,
                                         After(cams[0]));
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  EXPECT_EQ(parsed->camera.forward().x, forward.x);
  // The layout before the compact fields: flags 8 (camera change) alone, u32 lengths.
  codec::ByteWriter old;
  old.U32(1), old.U8(8);
  codec::WriteCameraDelta(cams[1], cams[0], &old);
  old.U32(0xabcd), old.U32(3), old.Bytes(f.unit), old.U32(0);
  auto legacy = codec::ParseVideoPayload(old.bytes(), 64, 64, After(cams[0]));
  ASSERT_TRUE(legacy.ok()) << legacy.status().ToString();
  EXPECT_EQ(legacy->checksum, 0xabcdu);
  EXPECT_EQ(legacy->unit, f.unit);
  // Both camera changes at once, and a length that is not LEB128's shortest form, are damage.
  f.camera = cams[1];
  std::vector<uint8_t> both = codec::EncodeVideoPayload(f, After(cams[0]));
  both[4] |= 8;
  EXPECT_FALSE(codec::ParseVideoPayload(both, 64, 64, After(cams[0])).ok());
  const std::vector<uint8_t> overlong = {0x83, 0x00}, huge = {0xff, 0xff, 0xff, 0xff, 0x7f};
  for (const auto& bytes : {overlong, huge}) {
    codec::ByteReader r(bytes);
    r.Varint();
    EXPECT_FALSE(r.ok());
  }
  const std::vector<uint8_t> big = {0xff, 0xff, 0xff, 0xff, 0x0f};
  codec::ByteReader r(big);
  EXPECT_EQ(r.Varint(), 0xffffffffu);
  EXPECT_TRUE(r.ok());
}

// Look-ahead coding (a slow path's archive): frames out late but in order, one per camera, the
// first alone a key frame, no warp and no depth; any VideoDecoder reads them exactly. Paths
// shorter than the look-ahead, a single frame and a still camera included.
TEST(VideoCoding, LookaheadFramesComeOutInOrderAndDecodeExactly) {
  Scene scene(Head());
  const ibr::Vec3 c = scene.bounds.Center();
  const Camera still = LookAt(c + ibr::Vec3(0, -300, 0), c, 48, 48);
  const std::vector<std::vector<Camera>> paths = {
      Orbit(scene.bounds, 12, 24, 48), {still}, {still, still, still}, Orbit(scene.bounds, 3, 3, 48)};
  for (size_t k = 0; k < paths.size(); ++k)
    for (int lookahead : {1, 4, 35}) {
      codec::VideoStreamInfo info = scene.Info(paths[k][0]);
      codec::VideoSettings s;
      s.av1.cpuUsed = 8;
      auto enc = codec::LookaheadVideoEncoder::Create(*scene.caster, info, s, lookahead).value();
      Encoded out;
      for (const Camera& cam : paths[k]) {
        auto frames = enc->Encode(cam);
        ASSERT_TRUE(frames.ok()) << frames.status().ToString();
        for (auto& e : *frames) out.frames.push_back(e.frame), out.finals.push_back(e.finalImage);
      }
      auto rest = enc->Finish();
      ASSERT_TRUE(rest.ok()) << rest.status().ToString();
      for (auto& e : *rest) out.frames.push_back(e.frame), out.finals.push_back(e.finalImage);
      ASSERT_EQ(out.frames.size(), paths[k].size()) << k << " lookahead " << lookahead;
      for (size_t i = 0; i < out.frames.size(); ++i) {
        const codec::VideoFrame& f = out.frames[i];
        EXPECT_EQ(f.frameIndex, i);
        EXPECT_EQ(f.key, i == 0);
        EXPECT_TRUE(!f.anchor && !f.warped && f.depth.empty());
        EXPECT_EQ(f.camera.pose().eye.x, paths[k][i].pose().eye.x);
      }
      ExpectDecodesExactly(info, out, 2);
    }
  codec::VideoStreamInfo info = scene.Info(still);
  EXPECT_FALSE(codec::LookaheadVideoEncoder::Create(*scene.caster, info, {}, 0).ok());
  auto enc = codec::LookaheadVideoEncoder::Create(*scene.caster, info, {}, 4).value();
  EXPECT_FALSE(enc->Encode(LookAt(c + ibr::Vec3(0, -300, 0), c, 32, 48)).ok());  // another size
}

// Bytes and mean PSNR of a path through the low-delay (lookahead 0) or the look-ahead coding.
std::pair<double, double> RatePsnr(const Scene& scene, const std::vector<Camera>& cams,
                                   int quantizer, int lookahead) {
  codec::VideoStreamInfo info = scene.Info(cams[0]);
  codec::VideoSettings s;
  s.av1.cpuUsed = 6, s.av1.quantizer = quantizer;
  s.warp = false;
  std::vector<codec::EncodedVideoFrame> frames;
  if (lookahead == 0) {
    auto enc = codec::VideoEncoder::Create(*scene.caster, info, s).value();
    for (const Camera& cam : cams) frames.push_back(enc->Encode(cam).value());
  } else {
    auto enc = codec::LookaheadVideoEncoder::Create(*scene.caster, info, s, lookahead).value();
    for (const Camera& cam : cams) {
      auto out = enc->Encode(cam);
      for (auto& f : *out) frames.push_back(std::move(f));
    }
    auto rest = enc->Finish();
    for (auto& f : *rest) frames.push_back(std::move(f));
  }
  double bytes = 0, psnr = 0;
  for (const auto& f : frames) {
    bytes += static_cast<double>(f.frame.unit.size());
    psnr += ibr::Psnr(f.finalImage, f.render) / static_cast<double>(frames.size());
  }
  return {bytes, psnr};
}

// The look-ahead pays where the camera moves slowly (libaom's alt-ref frames): at the PSNR it
// reaches, the low-delay coding (interpolated between two of its levels) needs more bytes.
TEST(VideoCoding, LookaheadSpendsFewerBitsOnASlowPath) {
  Scene scene(Head());
  auto cams = Orbit(scene.bounds, 24, 24, 96);  // 1 degree a frame
  for (int q : {32, 40}) {
    auto [ra, pa] = RatePsnr(scene, cams, q, 35);
    auto [r0, p0] = RatePsnr(scene, cams, q, 0);
    auto [r1, p1] = RatePsnr(scene, cams, q - 12, 0);
    ASSERT_TRUE(p0 <= pa && pa <= p1) << q << ": " << p0 << " " << pa << " " << p1;
    const double lowDelay = r0 * std::pow(r1 / r0, (pa - p0) / (p1 - p0));  // log-rate line
    EXPECT_LT(ra, 0.95 * lowDelay) << "quality " << q;
  }
}

}  // namespace

// Rate control on a model of AV1 (bytes halve every 8 quantizer steps, a scene whose cost jumps
// 4x and back, a still stretch of tiny frames): the bytes of 30 frames once settled stay within
// 15 % of the budget, and the first frame after the still stretch is no burst.
TEST(RateControl, FollowsTheBudgetThroughChangesOfContent) {
  for (double target : {1000.0, 4000.0}) {
    codec::RateController rate(target, 32);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> noise(0.85, 1.15);
    double window = 0;
    for (int frame = 0; frame < 240; ++frame) {
      const double complexity =
          frame >= 90 && frame < 150 ? 4.0 : (frame >= 180 && frame < 210 ? 0.01 : 1.0);
      const double model = 5e4 * complexity * std::exp2(-rate.quantizer() / 8.0) * noise(rng);
      const size_t bytes = frame == 0 ? static_cast<size_t>(8 * model) : static_cast<size_t>(model);
      if (frame == 210) {
        EXPECT_LT(static_cast<double>(bytes), 2.0 * target);
      }
      rate.Update(bytes, frame == 0);
      window += static_cast<double>(bytes);
      if (frame % 30 == 29) {
        // Settled: 30 frames after the start, the jump up (90) and the jump back (150).
        const bool settled = frame == 59 || frame == 89 || frame == 149 || frame == 239;
        if (settled) {
          EXPECT_NEAR(window / 30, target, 0.15 * target) << "frames to " << frame;
        }
        if (frame == 209) {
          EXPECT_LT(window / 30, target);  // still: below
        }
        window = 0;
      }
    }
  }
}

// The real encoder with --bitrate: two budgets 4x apart give bytes within 20 % of each (frames
// after the first 10), and the stream still decodes bit for bit.
TEST(VideoCoding, BitrateHoldsTheBudgetAndDecodesExactly) {
  Scene scene(Head());
  auto cams = Orbit(scene.bounds, 60, 360, 64);
  codec::VideoStreamInfo info = scene.Info(cams[0]);
  for (double target : {150.0, 600.0}) {
    codec::VideoSettings s;
    s.av1.cpuUsed = 8;
    s.warpMinDegrees = 0;
    s.targetBytesPerFrame = target;
    Encoded enc = EncodeVideo(scene, cams, info, s);
    double bytes = 0;
    for (size_t i = 10; i < enc.frames.size(); ++i)
      bytes += static_cast<double>(enc.frames[i].unit.size() + enc.frames[i].depth.size());
    EXPECT_NEAR(bytes / (enc.frames.size() - 10), target, 0.2 * target);
    ExpectDecodesExactly(info, enc, 2);
  }
}
