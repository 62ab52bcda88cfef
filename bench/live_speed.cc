// Live mode in both codings on the same poses (app::LiveSession, what ibrac-gui's live worker
// runs for each pose the user drags to): for each pose of a path, the time to its exact frame
// (LiveSession::Show in the paper's coding; ShowVideo in the compact one, the GUI's settings:
// the client's decoding included) and to its preview shown meanwhile (the GUI's: the paper's
// codec::StreamDecoder from the newest I-frame and the frame shown, the video coding's
// codec::VideoPreviewer; the coarse pass above 200,000 pixels, codec::PreviewStep). Mean and
// p99 of each, the frames' bytes, and each coding's PSNR of the sequence against full renders;
// then the previews again as a drag in the GUI has them: while app::LiveWorker renders the pose.
// Usage: live_speed VOLUME [--frames 60] [--degrees 180] [--size 512x512]
#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <vector>

#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include "app/output/heap.h"
#include "app/pipeline/live_session.h"
#include "app/pipeline/live_worker.h"
#include "codec/archive_decoder.h"
#include "codec/frame_payload.h"
#include "ibr/image_metrics.h"
#include "ibr/stopwatch.h"

namespace {

struct Times {
  std::vector<double> ms;
  double Mean() const {
    double s = 0;
    for (double m : ms) s += m;
    return ms.empty() ? 0 : s / ms.size();
  }
  double P99() const {
    if (ms.empty()) return 0;
    std::vector<double> v = ms;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<size_t>(std::ceil(0.99 * v.size())) - 1)];
  }
};

struct Run {
  Times exact, preview;
  uint64_t bytes = 0;
  double mse = 0;  // mean over the frames, RGB, against full renders
  void Add(const ibr::Frame& shown, const ibr::Frame& truth, size_t frames) {
    const double p = ibr::Psnr(shown, truth);
    if (std::isfinite(p)) mse += 255.0 * 255.0 / std::pow(10.0, p / 10.0) / frames;
  }
  double Psnr() const { return mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : 99.0; }
};

// The paper's coding: the exact frame, the preview the GUI shows before it, an I-frame's or a
// predicted frame's payload bytes as a server would send them.
Run Paper(app::Scene& scene, const std::vector<ibr::Frame>& truth) {
  Run run;
  app::LiveSession live(scene);
  codec::StreamDecoder preview(scene.Header());
  for (size_t k = 0; k < truth.size(); ++k) {
    const ibr::Camera& c = truth[k].camera;
    auto t0 = ibr::Clock::now();
    auto p = preview.Preview(c, codec::PreviewStep(c.width(), c.height()));
    if (p.ok()) run.preview.ms.push_back(ibr::MsSince(t0));
    t0 = ibr::Clock::now();
    const ibr::EncodedFrame* f = live.Show(c.pose());
    run.exact.ms.push_back(ibr::MsSince(t0));
    if (f->type == ibr::FrameType::kIFrame) {
      preview.AddIFrame(f->referenceId, *f->iframe);
      run.bytes += codec::EncodeIFramePayload(k, f->referenceId, *f->iframe, f->checksum, 1,
                                              codec::PlaneCoding::kZstd, scene.encoder.depthQuantum)
                       .size();
    } else {
      run.bytes +=
          codec::EncodePredictedPayload(k, f->referenceId, f->finalImage, f->order, f->residual,
                                        f->checksum, codec::ResidualCoder::kPredictedZstd)
              .size();
    }
    preview.SetShown(f->finalImage);
    run.Add(f->finalImage, truth[k], truth.size());
  }
  return run;
}

// The compact coding, as the GUI's live mode sets it up (ui/main_window.cc, LiveVideoOptions).
ibr::StatusOr<Run> Video(app::Scene& scene, const std::vector<ibr::Frame>& truth) {
  Run run;
  app::VideoOptions v;
  v.warpMinDegrees = 0, v.lookahead = 0, v.speed = 8;
  app::LiveSession live(scene, v);
  std::optional<codec::VideoPreviewer> previewer;
  for (const ibr::Frame& t : truth) {
    const ibr::Camera& c = t.camera;
    auto t0 = ibr::Clock::now();
    if (previewer) {
      auto p = previewer->Preview(c, codec::PreviewStep(c.width(), c.height()));
      if (p.ok()) run.preview.ms.push_back(ibr::MsSince(t0));
    }
    t0 = ibr::Clock::now();
    auto shown = live.ShowVideo(c.pose());
    if (!shown.ok()) return shown.status();
    run.exact.ms.push_back(ibr::MsSince(t0));
    previewer = (*shown)->previewer;
    run.bytes += (*shown)->bytes;
    run.Add((*shown)->encoded.finalImage, t, truth.size());
  }
  return run;
}

// As the GUI's drag: each pose handed to app::LiveWorker and its preview computed at once on this
// thread (the GUI's), while the worker renders that pose's exact frame on the same cores.
Times Busy(app::Scene& scene, const std::vector<ibr::Frame>& truth, bool video) {
  app::VideoOptions v;
  v.warpMinDegrees = 0, v.lookahead = 0, v.speed = 8;
  std::optional<app::LiveSession> live;
  if (video)
    live.emplace(scene, v);
  else
    live.emplace(scene);
  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  app::LiveWorker worker(*live, scene.caster->background(), [&] {
    std::lock_guard lock(m);
    done = true;
    cv.notify_one();
  });
  codec::StreamDecoder paper(scene.Header());
  std::optional<codec::VideoPreviewer> previewer;
  Times t;
  for (const ibr::Frame& f : truth) {
    const ibr::Camera& c = f.camera;
    {
      std::lock_guard lock(m);
      done = false;
    }
    worker.Request(c.pose());
    const auto t0 = ibr::Clock::now();
    const int step = codec::PreviewStep(c.width(), c.height());
    const bool shown =
        video ? previewer && previewer->Preview(c, step).ok() : paper.Preview(c, step).ok();
    if (shown) t.ms.push_back(ibr::MsSince(t0));
    std::unique_lock lock(m);
    cv.wait(lock, [&] { return done; });
    lock.unlock();
    std::optional<app::LiveWorker::Shown> frame = worker.Take();
    if (!frame) continue;
    if (video) {
      previewer = frame->previewer;
    } else {
      if (frame->iframe) paper.AddIFrame(frame->iframeId, *frame->iframe);
      paper.SetShown(frame->final);
    }
  }
  return t;
}

void Print(const char* name, const Run& r) {
  fmt::print(
      "{:8s} exact frame mean {:7.1f} ms p99 {:7.1f} | preview mean {:5.1f} ms p99 {:5.1f} "
      "({} previews) | {} bytes, PSNR of the sequence {:.2f} dB\n",
      name, r.exact.Mean(), r.exact.P99(), r.preview.Mean(), r.preview.P99(), r.preview.ms.size(),
      r.bytes, r.Psnr());
}

}  // namespace

int main(int argc, char** argv) {
  app::KeepFrameBuffersInTheHeap();  // as the GUI's main does
  app::SceneOptions o;
  o.degrees = 180;
  CLI::App cli{"live mode in both codings: pose to exact frame and to preview"};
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
  std::vector<ibr::Frame> truth;
  if (auto st = app::RenderPath(*scene, &truth); !st.ok()) {
    fmt::print(stderr, "{}\n", st.message());
    return 1;
  }
  const Run paper = Paper(*scene, truth);
  auto video = Video(*scene, truth);
  if (!video.ok()) {
    fmt::print(stderr, "{}\n", video.status().message());
    return 1;
  }
  Print("exact", paper);
  Print("compact", *video);
  for (const bool v : {false, true}) {
    const Times busy = Busy(*scene, truth, v);
    fmt::print(
        "{:8s} preview while the live worker renders the pose: mean {:5.1f} ms p99 {:5.1f} ({} "
        "previews)\n",
        v ? "compact" : "exact", busy.Mean(), busy.P99(), busy.ms.size());
  }
  fmt::print("compact against exact: {:.1f}x fewer bytes, exact frame {:.2f}x the time\n",
             static_cast<double>(paper.bytes) / video->bytes,
             video->exact.Mean() / paper.exact.Mean());
  return 0;
}
