// Where the video coding's warp gains and loses bits at fast motion (issue 12's fast-turn
// target), every structure on the same frames and quantizers; bytes are the AV1 units and the
// depth sent (no container), PSNR the mean over frames against the full render. Structures
// (--only NAME ...; default all):
//   in-order              codec::VideoEncoder as `ibrac encode --coding video` ran it before
//                         2026-12-17 (the exact warp rules): the baseline of every BD-rate
//   in-order-noguard(-bg) the likely rules one by one: no silhouette guard, then background
//   noguard-bg-threshold  from the decoded colour, then a connectivity threshold of
//   noguard-threshold     --threshold-scale x the scene's (and without the background rule)
//   in-order-bg           the background rule alone
//   depth-every-N         depth sent every N frames (--anchor-every), quantizer q + --depth-delta
//   in-order-oracle       the warp of the decoded previous frame with R_M's exact depth (free)
//   chain-truth-at        a chain of rebuilt depths (--chain: 0 none, 1 the possible hits,
//                         2 the definite pixels, 3 all take R_M's exact depth; 4 possible hits
//                         made background; 5..99: possible hits from the next N-th frame's
//                         depth; 100..108: the possible hits' depth guessed, FillPossibleDepth;
//                         109, 111, 112: extrapolated, ExtrapolatePossibleDepth; 110: the definite
//                         pixels' depth from R_I with the scene's one-voxel threshold where it
//                         finds a definite hit; 121..124: the possible hits moved per block by an
//                         offset, OffsetPossibleDepth)
//   in-order-nowarp       plain AV1 in the same slot structure
//   pairs(-nowarp)        every second frame coded first, the one between from both sides
//                         (LAST, BWDREF, the two references' merged warp), its quantizer raised
//                         by --b-delta
// Usage: warp_structure VOLUME [--frames N] [--degrees D] [--size WxH] [--q 16 24 32 40] ...
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include "app/pipeline/scene_setup.h"
#include "codec/depth_coder.h"
#include "codec/warp_video.h"
#include "ibr/image_metrics.h"
#include "ibr/references.h"

namespace {

struct Point {
  double bytes = 0, psnr = 0, depthBytes = 0;
  int frames = 0;
};

struct Run {
  const app::Scene& scene;
  codec::VideoStreamInfo info;
  std::vector<ibr::Camera> cams;
  std::vector<ibr::Frame> renders;
};

void Add(Point* p, size_t bytes, const std::vector<uint8_t>& recon, const ibr::Frame& render,
         const ibr::Camera& cam) {
  p->bytes += static_cast<double>(bytes);
  p->psnr += ibr::Psnr(codec::FrameFromRgb(cam, recon), render);
  ++p->frames;
}

Point InOrder(const Run& r, int q, int anchorEvery = 6, int depthDelta = 24, bool bgRule = false,
              bool guard = true, double thresholdScale = 1) {
  codec::VideoStreamInfo info = r.info;
  info.prediction.silhouetteGuard = guard;
  info.prediction.concavityThreshold *= thresholdScale;
  info.backgroundFromColour = bgRule;
  codec::VideoSettings s;
  s.av1.quantizer = q;
  s.anchorEvery = anchorEvery;
  s.depthQuality = std::min(63, q + depthDelta);
  s.warpMinDegrees = 0;
  auto enc = codec::VideoEncoder::Create(*r.scene.caster, info, s).value();
  Point p;
  for (size_t i = 0; i < r.cams.size(); ++i) {
    auto e = enc->Encode(r.cams[i]).value();
    p.bytes += static_cast<double>(e.frame.unit.size() + e.frame.depth.size());
    p.depthBytes += static_cast<double>(e.frame.depth.size());
    p.psnr += ibr::Psnr(e.finalImage, e.render);
    ++p.frames;
  }
  return p;
}

// The warp of `camera` from two decoded references (primary `a`), possible hits filled at the
// primary's hint, else from `previous` (a's colour).
std::vector<uint8_t> WarpFromBoth(const ibr::Frame& a, const ibr::Frame& b,
                                  const ibr::Camera& camera, const codec::VideoStreamInfo& info,
                                  std::span<const uint8_t> previous) {
  ibr::ImageBasedRenderer ra(a, info.bounds, info.prediction), rb(b, info.bounds, info.prediction);
  const ibr::ImageBasedRenderer* both[] = {&ra, &rb};
  ibr::ExtractedImage e(camera);
  ibr::ExtractFromReferences(both, &e);
  std::vector<uint8_t> rgb(3 * e.frame.PixelCount());
  const int w = camera.width();
  for (size_t i = 0; i < e.frame.PixelCount(); ++i) {
    ibr::Rgba8 c = e.frame.color[i];
    if (e.classes[i] == ibr::PixelClass::kPossibleHit &&
        !ibr::ColorAtHint(a, camera, static_cast<int>(i % w), static_cast<int>(i / w), e.hints[i],
                          &c))
      c = {previous[3 * i], previous[3 * i + 1], previous[3 * i + 2], 255};
    rgb[3 * i] = c.r, rgb[3 * i + 1] = c.g, rgb[3 * i + 2] = c.b;
  }
  return rgb;
}

// P-frame chain slots 0..2 rotate as codec::InOrderPlan's; the frame between takes LAST (the P
// before), BWDREF (the P after), LAST2, and its warp in slot 3, which the frames between refresh.
codec::Av1ReferencePlan BetweenPlan(uint32_t t, bool warp) {
  codec::Av1ReferencePlan p = codec::InOrderPlan(t, false);
  const int8_t before = p.slot[0], after = p.slot[3];
  for (auto& s : p.slot) s = before;
  p.slot[1] = codec::InOrderPlan(t, false).slot[1];
  p.slot[4] = after;
  p.slot[3] = 3;
  p.use = 1 | 1 << 4 | (t >= 3 ? 1 << 1 : 0) | (warp ? 1 << 3 : 0);
  p.refresh = 1 << 3;
  p.warpSlot = warp ? 3 : -1;
  return p;
}

Point Pairs(const Run& r, int q, int bDelta, bool warp) {
  codec::Av1Settings a;
  a.quantizer = q;
  auto av1 = codec::Av1Encoder::Create(r.info.width, r.info.height, a).value();
  auto depthCoder =
      codec::Av1PlaneEncoder::Create(r.info.width, r.info.height, std::min(63, q + 24), 4).value();
  codec::VideoState chain(r.info);  // the P frames' references, as a decoder rebuilds them
  Point p;
  std::vector<uint8_t> recon, prevRgb;
  auto code = [&](size_t i, uint32_t t) {  // a P frame, t-th after the key frame
    codec::VideoFrame f;
    f.frameIndex = static_cast<uint32_t>(i), f.camera = r.cams[i], f.key = i == 0;
    f.anchor = warp && (t % 3 == 0);
    f.warped = warp && !f.key && codec::WarpAllowed(t);
    codec::Warp w = warp && !f.key ? chain.Predict(f.camera) : codec::Warp{};
    auto plan = codec::InOrderPlan(t, f.warped);
    auto unit =
        f.key ? av1->Encode(ibr::RgbBytes(r.renders[i]), {}, true, &recon)
              : av1->Encode(ibr::RgbBytes(r.renders[i]),
                            f.warped ? std::span<const uint8_t>(w.rgb) : std::span<const uint8_t>(),
                            plan, &recon);
    f.unit = unit.value();
    if (f.anchor) {
      ibr::Frame d = r.renders[i];
      ibr::NormalizeIFrame(&d, r.info.depthQuantum);
      f.depth = codec::EncodeLossyDepth(d, r.info.depthQuantum, depthCoder.get()).value();
    }
    Add(&p, f.unit.size() + f.depth.size(), recon, r.renders[i], r.cams[i]);
    if (warp) (void)chain.Advance(f, recon, std::move(w));
    prevRgb = recon;
  };
  code(0, 0);
  uint32_t t = 0;
  const size_t n = r.cams.size();
  for (size_t last = 0; last + 1 < n;) {
    const size_t next = std::min(last + 2, n - 1);
    auto before = chain.reference();
    const std::vector<uint8_t> beforeRgb = prevRgb;
    code(next, ++t);
    if (next == last + 2) {
      const size_t b = last + 1;
      const bool bw = warp && t >= 2 && before;
      std::vector<uint8_t> w;
      if (bw) w = WarpFromBoth(*before, *chain.reference(), r.cams[b], r.info, beforeRgb);
      (void)av1->SetQuantizer(std::min(63, q + bDelta));
      auto unit = av1->Encode(ibr::RgbBytes(r.renders[b]), w, BetweenPlan(t, bw), &recon).value();
      (void)av1->SetQuantizer(q);
      Add(&p, unit.size(), recon, r.renders[b], r.cams[b]);
    }
    last = next;
  }
  return p;
}

// A guess at the possible hits' depth in place of the walk's hint: from their definite
// neighbours within 3 pixels (mode 0 the farthest, 1 the nearest, 2 the one whose decoded
// colour is closest, 3 the median), or the hint moved along the ray by 1, 2, 4, -1 or 8 mm
// (modes 4..8). Measured worse than or within noise of the hint (docs/benchmarks.md).
void FillPossibleDepth(ibr::Frame* f, const std::vector<uint8_t>& possible, int mode) {
  if (mode >= 4) {
    const float off[] = {1.f, 2.f, 4.f, -1.f, 8.f};
    for (size_t k = 0; k < possible.size(); ++k)
      if (possible[k] && f->depth[k] != ibr::kBackgroundDepth) f->depth[k] += off[mode - 4];
    return;
  }
  const int w = f->camera.width(), h = f->camera.height(), r = 3;
  std::vector<float> out = f->depth;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t k = static_cast<size_t>(y) * w + x;
      if (!possible[k]) continue;
      float best = -1, bestScore = 1e30f;
      std::vector<float> all;
      const ibr::Rgba8 c = f->color[k];
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const int X = x + dx, Y = y + dy;
          if (X < 0 || Y < 0 || X >= w || Y >= h) continue;
          const size_t j = static_cast<size_t>(Y) * w + X;
          const float d = f->depth[j];
          if (possible[j] || d == ibr::kBackgroundDepth) continue;
          const ibr::Rgba8 n = f->color[j];
          const float colourGap =
              float(std::abs(n.r - c.r) + std::abs(n.g - c.g) + std::abs(n.b - c.b));
          const float score = mode == 0   ? -d
                              : mode == 1 ? d
                                          : colourGap * 100.f + float(dx * dx + dy * dy);
          all.push_back(d);
          if (score < bestScore) bestScore = score, best = d;
        }
      if (mode == 3 && !all.empty()) {
        std::nth_element(all.begin(), all.begin() + all.size() / 2, all.end());
        best = all[all.size() / 2];
      }
      if (best > 0) out[k] = best;
    }
  f->depth = std::move(out);
}

// The possible hits' depth moved, per block of 2^(mode - 118) pixels (mode 121: 8x8 ... 124:
// 64x64), by one offset in whole mm (the median of R_M's depth minus the hint over the block's
// possible hits, clamped to -16..31) or made background where most of them are background in
// R_M's depth: what a per-block side channel could buy. Returns the symbols' entropy in bits
// (the bytes such a channel would cost, coded with this run's histogram of this frame).
double OffsetPossibleDepth(ibr::Frame* f, const ibr::Frame& truth,
                           const std::vector<uint8_t>& possible, int mode) {
  const int w = f->camera.width(), h = f->camera.height(), b = 1 << (mode - 118);
  std::vector<int> histogram(49, 0);
  int blocks = 0;
  for (int by = 0; by < h; by += b)
    for (int bx = 0; bx < w; bx += b) {
      std::vector<float> errors;
      int background = 0;
      std::vector<size_t> at;
      for (int y = by; y < std::min(h, by + b); ++y)
        for (int x = bx; x < std::min(w, bx + b); ++x) {
          const size_t k = static_cast<size_t>(y) * w + x;
          if (!possible[k] || f->depth[k] == ibr::kBackgroundDepth) continue;
          at.push_back(k);
          if (truth.depth[k] == ibr::kBackgroundDepth)
            ++background;
          else
            errors.push_back(truth.depth[k] - f->depth[k]);
        }
      if (at.empty()) continue;
      ++blocks;
      if (background * 2 > static_cast<int>(at.size())) {
        ++histogram[48];
        for (size_t k : at) f->depth[k] = ibr::kBackgroundDepth;
        continue;
      }
      std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
      const int off = std::clamp(static_cast<int>(std::lround(errors[errors.size() / 2])), -16, 31);
      ++histogram[off + 16];
      for (size_t k : at) f->depth[k] += static_cast<float>(off);
    }
  double bits = 0;
  for (int n : histogram)
    if (n) bits -= n * std::log2(double(n) / blocks);
  return bits;
}

// The possible hits' depth extrapolated linearly from the definite hits beside them: along each
// of the 8 directions the first two definite hits within 6 pixels continue the surface to the
// pixel; mode 9 takes the nearest direction's, 11 the one closest to the hint, 12 the mean of
// the hint and the nearest direction's.
void ExtrapolatePossibleDepth(ibr::Frame* f, const std::vector<uint8_t>& possible, int mode) {
  const int w = f->camera.width(), h = f->camera.height();
  std::vector<float> out = f->depth;
  auto definite = [&](int X, int Y) {
    if (X < 0 || Y < 0 || X >= w || Y >= h) return -1.f;
    const size_t j = static_cast<size_t>(Y) * w + X;
    return possible[j] || f->depth[j] == ibr::kBackgroundDepth ? -1.f : f->depth[j];
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t k = static_cast<size_t>(y) * w + x;
      const float hint = f->depth[k];
      if (!possible[k] || hint == ibr::kBackgroundDepth) continue;
      float best = -1, bestScore = 1e30f;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (!dx && !dy) continue;
          for (int a = 1; a <= 6; ++a) {
            const float d1 = definite(x + a * dx, y + a * dy);
            if (d1 < 0) continue;
            const float d2 = definite(x + (a + 1) * dx, y + (a + 1) * dy);
            if (d2 < 0) break;
            const float e = d1 + (d1 - d2) * static_cast<float>(a);
            const float score = mode == 11 ? std::fabs(e - hint) : static_cast<float>(a);
            if (e > 0 && score < bestScore) bestScore = score, best = e;
            break;
          }
        }
      if (best > 0) out[k] = mode == 12 ? 0.5f * (best + hint) : best;
    }
  f->depth = std::move(out);
}

// In order, the warp from a chain of rebuilt references (frame 0's exact depth, then each
// frame's warp depth) where `truthAt` says which pixels take R_M's exact depth instead:
// 0 none, 1 the possible hits, 2 the definite pixels, 3 all (the oracle: the warp of the decoded
// previous frame with R_M's exact depth), 4 the possible hits made background, >= 5 the possible
// hits from the next truthAt-th frame's depth; kNoWarp: no warp at all. Depth not counted.
constexpr int kNoWarp = -1;
Point InOrderChain(const Run& r, int q, int truthAt) {
  codec::Av1Settings a;
  a.quantizer = q;
  auto av1 = codec::Av1Encoder::Create(r.info.width, r.info.height, a).value();
  Point p;
  std::vector<uint8_t> recon;
  std::optional<ibr::Frame> ref;
  for (size_t i = 0; i < r.cams.size(); ++i) {
    codec::Warp w;
    if (ref) w = codec::WarpPicture(*ref, r.cams[i], recon, r.info.bounds, r.info.prediction);
    const bool offer = ref && codec::WarpAllowed(static_cast<uint32_t>(i));
    auto unit = av1->Encode(ibr::RgbBytes(r.renders[i]),
                            offer ? std::span<const uint8_t>(w.rgb) : std::span<const uint8_t>(),
                            i == 0, &recon)
                    .value();
    Add(&p, unit.size(), recon, r.renders[i], r.cams[i]);
    if (truthAt == kNoWarp) continue;  // no reference is ever made
    ibr::Frame truth = r.renders[i];
    ibr::NormalizeIFrame(&truth, r.info.depthQuantum);
    ibr::Frame next = codec::FrameFromRgb(r.cams[i], recon);
    next.depth = truth.depth;
    if (ref) {
      std::vector<uint8_t> possible(next.PixelCount(), 0);
      for (uint32_t k : w.possibleAt) possible[k] = 1;
      for (size_t k = 0; k < next.PixelCount(); ++k) {
        const bool keepTruth =
            truthAt == 3 || (truthAt == 1 && possible[k]) || (truthAt == 2 && !possible[k]);
        if (!keepTruth) next.depth[k] = w.depth[k];
        if (truthAt == 4 && possible[k]) next.depth[k] = ibr::kBackgroundDepth;
      }
      if (truthAt >= 100 && truthAt < 109) FillPossibleDepth(&next, possible, truthAt - 100);
      if (truthAt == 109 || truthAt == 111 || truthAt == 112)
        ExtrapolatePossibleDepth(&next, possible, truthAt - 100);
      if (truthAt >= 121 && truthAt <= 124)
        p.depthBytes += OffsetPossibleDepth(&next, truth, possible, truthAt) / 8;
      if (truthAt == 110) {  // the definite pixels' depth from R_I with the one-voxel links
        ibr::PredictionSettings strict = r.info.prediction;
        strict.concavityThreshold /= codec::kLikelyThresholdScale;
        ibr::ImageBasedRenderer ri(*ref, r.info.bounds, strict);
        ibr::ExtractedImage e(r.cams[i]);
        ri.Extract(&e);
        for (size_t k = 0; k < next.PixelCount(); ++k)
          if (e.classes[k] == ibr::PixelClass::kDefiniteHit && !possible[k])
            next.depth[k] = e.frame.depth[k];
      }
      if (truthAt >= 5 && truthAt < 100) {  // the possible hits' depth from the next anchor's
        const size_t every = static_cast<size_t>(truthAt), n = r.cams.size();
        ibr::Frame future = r.renders[std::min(n - 1, (i / every + 1) * every)];
        ibr::NormalizeIFrame(&future, r.info.depthQuantum);
        ibr::ImageBasedRenderer ri(future, r.info.bounds, r.info.prediction);
        ibr::ExtractedImage e(r.cams[i]);
        ri.Extract(&e);
        for (uint32_t k : w.possibleAt) {
          if (e.classes[k] == ibr::PixelClass::kDefiniteHit) next.depth[k] = e.frame.depth[k];
          if (e.classes[k] == ibr::PixelClass::kDefiniteMiss) next.depth[k] = ibr::kBackgroundDepth;
        }
      }
    }
    ibr::NormalizeIFrame(&next, r.info.depthQuantum);
    ref = std::move(next);
  }
  p.bytes += p.depthBytes;  // a side channel (modes 121..124), counted
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  app::SceneOptions o;
  std::vector<int> qs{16, 24, 32, 40}, deltas{4};
  CLI::App cli{"the warp's coding structures"};
  cli.add_option("volume", o.volume)->required();
  cli.add_option("--frames", o.frames);
  cli.add_option("--degrees", o.degrees);
  cli.add_option("--size", o.size);
  cli.add_option("--q", qs);
  cli.add_option("--b-delta", deltas);
  std::vector<int> anchorSpacings{1, 2, 3, 6}, depthDeltas{0, 8, 16, 24};
  cli.add_option("--anchor-every", anchorSpacings);
  cli.add_option("--depth-delta", depthDeltas);
  std::vector<int> chainModes{0, 1, 2, 3};
  cli.add_option("--chain", chainModes);
  std::vector<double> thresholdScales{2, 4, 16, 1e6};
  cli.add_option("--threshold-scale", thresholdScales);
  bool likelyChain = false;
  cli.add_flag("--likely-chain", likelyChain,
               "chain-truth-at and in-order-oracle warp with the likely rules");
  std::vector<std::string> only;
  cli.add_option("--only", only, "structures to run (default: all)");
  CLI11_PARSE(cli, argc, argv);
  auto scene = app::PrepareScene(o);
  if (!scene.ok()) {
    fmt::print(stderr, "{}\n", scene.status().message());
    return 1;
  }
  codec::ArchiveHeader header = scene->Header();
  header.coding = codec::Coding::kVideo;
  Run r{*scene, header.Video(), {}, {}};

  for (const auto& pose : scene->path.poses) {
    r.cams.push_back(ibr::Camera::FromPose(pose).value());
    r.renders.emplace_back(r.cams.back());
    scene->caster->RenderFrame(&r.renders.back());
  }
  Run likely = r;
  codec::UseLikelyWarpRules(&header);
  likely.info = header.Video();
  const double pixels = double(r.info.width) * r.info.height;
  auto want = [&](const std::string& name) {
    return only.empty() || std::find(only.begin(), only.end(), name) != only.end();
  };
  auto print = [&](const char* name, int q, int d, const Point& p) {
    fmt::print(
        "{{\"structure\": \"{}\", \"q\": {}, \"bDelta\": {}, \"bpp\": {:.5f}, \"psnr\": {:.3f}, "
        "\"depthBpp\": {:.5f}}}\n",
        name, q, d, 8 * p.bytes / (pixels * p.frames), p.psnr / p.frames,
        8 * p.depthBytes / (pixels * p.frames));
    std::fflush(stdout);
  };
  for (int q : qs) {
    if (want("in-order")) print("in-order", q, 0, InOrder(r, q));
    if (want("in-order-bg")) print("in-order-bg", q, 0, InOrder(r, q, 6, 24, true));
    if (want("in-order-noguard"))
      print("in-order-noguard", q, 0, InOrder(r, q, 6, 24, false, false));
    if (want("noguard-threshold"))
      for (double k : thresholdScales)
        print(fmt::format("noguard-threshold-x{}", k).c_str(), q, 0,
              InOrder(r, q, 6, 24, false, false, k));
    if (want("noguard-bg-threshold"))
      for (double k : thresholdScales)
        print(fmt::format("noguard-bg-threshold-x{}", k).c_str(), q, 0,
              InOrder(r, q, 6, 24, true, false, k));
    if (want("likely-anchors"))
      for (int every : anchorSpacings)
        for (int dd : depthDeltas)
          print(fmt::format("likely-anchors-every-{}", every).c_str(), q, dd,
                InOrder(r, q, every, dd, true, false, codec::kLikelyThresholdScale));
    if (want("in-order-noguard-bg"))
      print("in-order-noguard-bg", q, 0, InOrder(r, q, 6, 24, true, false));
    if (want("chain-truth-at"))
      for (int t : chainModes)
        print("chain-truth-at", q, t, InOrderChain(likelyChain ? likely : r, q, t));
    if (want("in-order-oracle"))
      print("in-order-oracle", q, 0, InOrderChain(likelyChain ? likely : r, q, 3));
    if (want("depth-every"))
      for (int every : anchorSpacings)
        for (int dd : depthDeltas)
          print(fmt::format("depth-every-{}", every).c_str(), q, dd, InOrder(r, q, every, dd));
    if (want("in-order-nowarp")) print("in-order-nowarp", q, 0, InOrderChain(r, q, kNoWarp));
    for (int d : deltas) {
      if (want("pairs")) print("pairs", q, d, Pairs(r, q, d, true));
      if (want("pairs-nowarp")) print("pairs-nowarp", q, d, Pairs(r, q, d, false));
    }
  }
  return 0;
}
