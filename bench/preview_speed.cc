// The client's preview of a new pose (codec::StreamDecoder::Preview), full against coarse, in
// one run on the same frames: walking an archive in display order as a client receives it, each
// frame's camera is previewed from what came before (the newest I-frame, or the video coding's
// last frame) at full resolution and with every `--step`-th pixel, then the frame is decoded.
// Reports the mean time of each, their ratio, and each preview's PSNR against the exact frame,
// beside the previous exact frame's (what a client without a preview shows meanwhile).
// Usage: preview_speed ARCHIVE [--step 2] [--repeat 3]   (paper-coding archives: encode with
// `--references newest`, as `ibrac serve` streams, so display order is decoding order)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include "app/output/heap.h"
#include "codec/archive.h"
#include "codec/archive_decoder.h"
#include "ibr/image_metrics.h"
#include "ibr/stopwatch.h"

namespace {

struct Tally {
  double ms = 0, psnr = 0;
  size_t n = 0;
  void Add(double m, double p) { ms += m, psnr += std::min(p, 99.0), ++n; }
  double Ms() const { return n ? ms / n : 0; }
  double Psnr() const { return n ? psnr / n : 0; }
};

// The fastest of `repeat` previews (the machine's noise removed), and the preview itself.
double TimePreview(const codec::StreamDecoder& d, const ibr::Camera& c, int step, int repeat,
                   ibr::Frame* shown) {
  double best = 1e30;
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = ibr::Clock::now();
    auto p = d.Preview(c, step);
    best = std::min(best, ibr::MsSince(t0));
    if (!p.ok()) {
      if (p.status().code() != ibr::StatusCode::kNotFound)
        fmt::print(stderr, "{}\n", p.status().message());
      return -1;
    }
    *shown = std::move(*p);
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  app::KeepFrameBuffersInTheHeap();  // as a client's main does
  std::string path;
  int step = 2, repeat = 3;
  CLI::App cli{"the client's preview, full against coarse"};
  cli.add_option("archive", path)->required();
  cli.add_option("--step", step)->check(CLI::Range(2, 8));
  cli.add_option("--repeat", repeat)->check(CLI::Range(1, 100));
  CLI11_PARSE(cli, argc, argv);
  auto reader = codec::ArchiveReader::Open(path);
  if (!reader.ok()) {
    fmt::print(stderr, "{}\n", reader.status().message());
    return 1;
  }
  codec::StreamDecoder decoder((*reader)->header());
  Tally full, coarse, unmoved;
  std::optional<ibr::Frame> previous;
  for (size_t k = 0; k < (*reader)->frameCount(); ++k) {
    const codec::StoredFrame& f = (*reader)->frame(k);
    ibr::Frame a(f.camera), b(f.camera);
    const double msFull = TimePreview(decoder, f.camera, 1, repeat, &a);
    const double msCoarse = TimePreview(decoder, f.camera, step, repeat, &b);
    auto exact = decoder.Decode(f);
    if (!exact.ok()) {
      fmt::print(stderr, "frame {}: {}\n", k, exact.status().message());
      return 1;
    }
    if (msFull >= 0 && msCoarse >= 0 && previous) {
      full.Add(msFull, ibr::Psnr(a, *exact));
      coarse.Add(msCoarse, ibr::Psnr(b, *exact));
      unmoved.Add(0, ibr::Psnr(*previous, *exact));
    }
    decoder.SetShown(*exact);  // as a client shows it
    previous = std::move(*exact);
  }
  if (full.n == 0) {
    fmt::print(stderr, "no frame could be previewed\n");
    return 1;
  }
  fmt::print(
      "{} previews of {}x{}: full {:.2f} ms ({:.2f} dB against the exact frame), coarse (step {}) "
      "{:.2f} ms ({:.2f} dB): {:.2f}x faster; the previous frame unmoved: {:.2f} dB\n",
      full.n, (*reader)->header().width, (*reader)->header().height, full.Ms(), full.Psnr(), step,
      coarse.Ms(), coarse.Psnr(), full.Ms() / coarse.Ms(), unmoved.Psnr());
  return 0;
}
