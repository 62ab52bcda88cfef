// Where the warp (R_I's picture offered to AV1 as a reference, codec::WarpPicture) loses its
// quality: for each frame of a path, the warp of the previous frame's full render (exact colour
// and depth: the open-loop bound of the video coding's warp) against the frame's full render,
// PSNR over definite pixels, over possible hits by the rule that made them, and by how they were
// filled; beside it the previous frame unmoved (what a zero-motion reference gives).
// Usage: warp_quality VOLUME [--frames N] [--degrees D] [--size WxH]
#include <array>
#include <cmath>
#include <cstdio>

#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include "app/pipeline/scene_setup.h"
#include "codec/warp_video.h"
#include "ibr/image_based_renderer.h"
#include "ibr/image_metrics.h"

namespace {

struct Sse {
  double sum = 0;
  size_t n = 0;
  void Add(const uint8_t* a, const uint8_t* b) {
    for (int k = 0; k < 3; ++k) sum += (double(a[k]) - b[k]) * (double(a[k]) - b[k]);
    ++n;
  }
  std::string Psnr() const {
    if (n == 0) return "-";
    const double mse = sum / (3.0 * n);
    return mse == 0 ? "inf" : fmt::format("{:.2f}", 10 * std::log10(255.0 * 255.0 / mse));
  }
};

std::vector<uint8_t> Rgb(const ibr::Frame& f) {
  std::vector<uint8_t> out(3 * f.PixelCount());
  for (size_t i = 0; i < f.PixelCount(); ++i)
    out[3 * i] = f.color[i].r, out[3 * i + 1] = f.color[i].g, out[3 * i + 2] = f.color[i].b;
  return out;
}

// The colour of the nearest pixel along the 8 directions whose class `accept` takes (the
// pixel's own warp colour when none within 32 pixels).
template <typename Accept>
const uint8_t* Nearest(const ibr::ExtractedImage& e, const std::vector<uint8_t>& warp, int x, int y,
                       Accept accept) {
  const int w = e.frame.width(), h = e.frame.height();
  for (int r = 1; r <= 32; ++r)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int u = x + dx * r, v = y + dy * r;
        if ((dx || dy) && u >= 0 && v >= 0 && u < w && v < h &&
            accept(e.classes[static_cast<size_t>(v) * w + u]))
          return &warp[3 * (static_cast<size_t>(v) * w + u)];
      }
  return &warp[3 * (static_cast<size_t>(y) * w + x)];
}

}  // namespace

int main(int argc, char** argv) {
  app::SceneOptions o;
  CLI::App cli{"the warp's quality by pixel class"};
  cli.add_option("volume", o.volume)->required();
  cli.add_option("--frames", o.frames);
  cli.add_option("--degrees", o.degrees);
  cli.add_option("--size", o.size);
  CLI11_PARSE(cli, argc, argv);
  auto scene = app::PrepareScene(o);
  if (!scene.ok()) {
    fmt::print(stderr, "{}\n", scene.status().message());
    return 1;
  }
  const ibr::PredictionSettings ps = scene->Prediction();
  std::vector<ibr::Frame> full;
  for (const auto& pose : scene->path.poses) {
    ibr::Frame f(ibr::Camera::FromPose(pose).value());
    scene->caster->RenderFrame(&f);
    ibr::NormalizeIFrame(&f, scene->encoder.depthQuantum);
    full.push_back(std::move(f));
  }
  Sse all, definite, still, hint, fallback, nearDefinite, nearHit, nearMiss;
  std::array<Sse, static_cast<size_t>(ibr::PossibleHitRule::kCount)> byRule;
  size_t pixels = 0;
  for (size_t t = 1; t < full.size(); ++t) {
    const std::vector<uint8_t> prev = Rgb(full[t - 1]), truth = Rgb(full[t]);
    const ibr::Camera& cam = full[t].camera;
    ibr::ImageBasedRenderer ri(full[t - 1], scene->bounds, ps);
    ibr::ExtractedImage e(cam);
    ri.Extract(&e);
    const codec::Warp warp = codec::WarpPicture(full[t - 1], cam, prev, scene->bounds, ps);
    for (size_t i = 0; i < e.classes.size(); ++i, ++pixels) {
      const uint8_t *w = &warp.rgb[3 * i], *g = &truth[3 * i];
      all.Add(w, g);
      still.Add(&prev[3 * i], g);
      if (e.classes[i] != ibr::PixelClass::kPossibleHit) {
        definite.Add(w, g);
        continue;
      }
      byRule[static_cast<size_t>(e.rules[i])].Add(w, g);
      const int x = static_cast<int>(i % cam.width()), y = static_cast<int>(i / cam.width());
      using C = ibr::PixelClass;
      nearDefinite.Add(Nearest(e, warp.rgb, x, y, [](C c) { return c != C::kPossibleHit; }), g);
      nearHit.Add(Nearest(e, warp.rgb, x, y, [](C c) { return c == C::kDefiniteHit; }), g);
      nearMiss.Add(Nearest(e, warp.rgb, x, y, [](C c) { return c == C::kDefiniteMiss; }), g);
      ibr::Rgba8 c;
      (ibr::ColorAtHint(full[t - 1], cam, static_cast<int>(i % cam.width()),
                        static_cast<int>(i / cam.width()), e.hints[i], &c)
           ? hint
           : fallback)
          .Add(w, g);
    }
  }
  // A frame between two renders (t - 1 and t + 1): each pixel from the first reference that
  // decides it, the nearer first; and the same frame from t - 2 alone (the far end's distance).
  Sse bidirectional, far;
  size_t bothPossible = 0, farPossible = 0, between = 0;
  for (size_t t = 2; t + 1 < full.size(); ++t) {
    const std::vector<uint8_t> truth = Rgb(full[t]);
    const ibr::Camera& cam = full[t].camera;
    ibr::ImageBasedRenderer before(full[t - 1], scene->bounds, ps),
        after(full[t + 1], scene->bounds, ps), older(full[t - 2], scene->bounds, ps);
    ibr::ExtractedImage a(cam), b(cam), o2(cam);
    before.Extract(&a);
    after.Extract(&b);
    older.Extract(&o2);
    const std::vector<uint8_t> prev = Rgb(full[t - 1]), prev2 = Rgb(full[t - 2]);
    const codec::Warp wa = codec::WarpPicture(full[t - 1], cam, prev, scene->bounds, ps);
    const codec::Warp wo = codec::WarpPicture(full[t - 2], cam, prev2, scene->bounds, ps);
    const std::vector<uint8_t> rb = Rgb(b.frame);
    for (size_t i = 0; i < a.classes.size(); ++i, ++between) {
      const bool pa = a.classes[i] == ibr::PixelClass::kPossibleHit;
      const bool pb = b.classes[i] == ibr::PixelClass::kPossibleHit;
      bothPossible += pa && pb;
      farPossible += o2.classes[i] == ibr::PixelClass::kPossibleHit;
      bidirectional.Add(pa && !pb ? &rb[3 * i] : &wa.rgb[3 * i], &truth[3 * i]);
      far.Add(&wo.rgb[3 * i], &truth[3 * i]);
    }
  }
  fmt::print(
      "between t-1 and t+1: possible hits {:.2f} %, warp PSNR {}; from t-2 alone: possible "
      "hits {:.2f} %, PSNR {}\n",
      100.0 * bothPossible / between, bidirectional.Psnr(), 100.0 * farPossible / between,
      far.Psnr());
  fmt::print("frames {} pixels {}\n", full.size() - 1, pixels);
  fmt::print(
      "warp PSNR all {}  definite {} ({:.2f} %)  possible hits by hint {} ({:.2f} %), "
      "by the previous pixel {} ({:.2f} %)\n",
      all.Psnr(), definite.Psnr(), 100.0 * definite.n / pixels, hint.Psnr(),
      100.0 * hint.n / pixels, fallback.Psnr(), 100.0 * fallback.n / pixels);
  for (size_t r = 1; r < byRule.size(); ++r)
    if (byRule[r].n)
      fmt::print("  rule {:14s} {:6.2f} % of pixels, PSNR {}\n",
                 ibr::PossibleHitRuleName(static_cast<ibr::PossibleHitRule>(r)),
                 100.0 * byRule[r].n / pixels, byRule[r].Psnr());
  fmt::print("possible hits filled from the nearest definite pixel {}, hit {}, miss {}\n",
             nearDefinite.Psnr(), nearHit.Psnr(), nearMiss.Psnr());
  fmt::print("previous frame unmoved: PSNR {}\n", still.Psnr());
  return 0;
}
