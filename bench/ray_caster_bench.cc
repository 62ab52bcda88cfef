// Micro benchmarks of R_M on a generated CT head: empty-space skipping against none (the
// baseline, same run), and the pixel-list path against the whole frame.
#include <benchmark/benchmark.h>

#include "volume/phantom.h"
#include "volume/ray_caster.h"

namespace {

const vol::Volume& Head() {
  static vol::Volume v = [] {
    vol::PhantomSpec spec;
    spec.kind = vol::PhantomKind::kHead;
    spec.dims = {128, 128, 128};
    spec.spacing = {1.75, 1.75, 1.75};
    return vol::MakePhantom(spec).value();
  }();
  return v;
}

ibr::Camera Cam() {
  ibr::CameraPose p;
  p.eye = {150, -500, 120};
  p.target = {0, 0, 0};
  p.width = p.height = 256;
  return ibr::Camera::FromPose(p).value();
}

void BM_Frame(benchmark::State& state) {
  vol::RenderSettings s;
  s.emptySpaceSkipping = state.range(0) != 0;
  auto caster =
      vol::RayCaster::Create(Head(), vol::PresetTransferFunction("ct-skin").value(), s).value();
  ibr::Frame f(Cam());
  for (auto _ : state) caster->RenderFrame(&f);
  state.counters["rays/s"] = benchmark::Counter(static_cast<double>(f.PixelCount()),
                                                benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Frame)->Arg(0)->Arg(1)->ArgName("skipping")->Unit(benchmark::kMillisecond);

void BM_PixelList(benchmark::State& state) {
  auto caster =
      vol::RayCaster::Create(Head(), vol::PresetTransferFunction("ct-skin").value(), {}).value();
  ibr::Frame f(Cam());
  std::vector<ibr::PixelRequest> list;
  for (uint32_t i = 0; i < f.PixelCount(); i += 10) list.push_back({i, 0.0f});
  for (auto _ : state) caster->RenderPixels(list, &f);
  state.counters["rays/s"] = benchmark::Counter(static_cast<double>(list.size()),
                                                benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_PixelList)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
