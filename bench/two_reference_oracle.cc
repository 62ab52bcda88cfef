// What a second reference would buy (issue 11 item 2, measured before it is built): for every
// frame between two I-frames of a path, R_I's possible hits from the I-frame before it, from the
// one after it, and from both (a pixel stays possible only when neither reference decides it).
// Same frames, same rules, one run; the ratio is the residual bidirectional prediction keeps.
// Usage: two_reference_oracle VOLUME [--generator orbit|zoom] [--frames N] [--every K] [--size WxH]
#include <cstdio>
#include <memory>

#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include "app/pipeline/scene_setup.h"
#include "ibr/image_based_renderer.h"

namespace {

std::shared_ptr<ibr::Frame> RenderIFrame(const app::Scene& scene, int index) {
  auto cam = ibr::Camera::FromPose(scene.path.poses[index]).value();
  auto f = std::make_shared<ibr::Frame>(cam);
  if (scene.encoder.prediction.frontRule) f->front.assign(f->PixelCount(), ibr::kBackgroundDepth);
  scene.caster->RenderFrame(f.get());
  ibr::NormalizeIFrame(f.get(), scene.encoder.depthQuantum);
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  app::SceneOptions o;
  int every = 6;
  CLI::App cli{"possible hits from the I-frame before, after, and both"};
  cli.add_option("volume", o.volume)->required();
  cli.add_option("--generator", o.generator)->check(CLI::IsMember({"orbit", "zoom"}));
  cli.add_option("--frames", o.frames)->check(CLI::Range(3, 100000));
  cli.add_option("--every", every, "I-frame spacing")->check(CLI::Range(2, 1000));
  cli.add_option("--size", o.size);
  CLI11_PARSE(cli, argc, argv);
  auto scene = app::PrepareScene(o);
  if (!scene.ok()) {
    fmt::print(stderr, "{}\n", scene.status().message());
    return 1;
  }
  const ibr::PredictionSettings ps = scene->Prediction();
  double before = 0, after = 0, both = 0;
  int frames = 0;
  for (int a = 0; a + every < o.frames; a += every) {
    auto A = RenderIFrame(*scene, a), B = RenderIFrame(*scene, a + every);
    ibr::ImageBasedRenderer ra(*A, scene->bounds, ps), rb(*B, scene->bounds, ps);
    for (int k = a + 1; k < a + every; ++k, ++frames) {
      auto cam = ibr::Camera::FromPose(scene->path.poses[k]).value();
      ibr::ExtractedImage ea(cam), eb(cam);
      ra.Extract(&ea);
      rb.Extract(&eb);
      size_t pa = 0, pb = 0, pab = 0;
      for (size_t i = 0; i < ea.classes.size(); ++i) {
        const bool x = ea.classes[i] == ibr::PixelClass::kPossibleHit;
        const bool y = eb.classes[i] == ibr::PixelClass::kPossibleHit;
        pa += x;
        pb += y;
        pab += x && y;
      }
      const double n = static_cast<double>(ea.classes.size());
      before += pa / n;
      after += pb / n;
      both += pab / n;
    }
  }
  if (frames == 0) return 1;
  fmt::print(
      "{} frames between I-frames {} apart: possible hits {:.2f} % from the I-frame before, "
      "{:.2f} % from the one after, {:.2f} % from both ({:.2f}x fewer than from the one "
      "before)\n",
      frames, every, 100 * before / frames, 100 * after / frames, 100 * both / frames,
      both > 0 ? before / both : 0.0);
  return 0;
}
