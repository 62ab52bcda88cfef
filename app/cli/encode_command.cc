// `ibrac encode`: a camera path into an archive, the paper's coding or the video coding.
#include "app/cli/encode_command.h"
#include "app/cli/command_line.h"

#include <unistd.h>

#include <cstdio>

#include <fmt/core.h>

#include "app/output/error_line.h"
#include "app/pipeline/archive_encode.h"
#include "app/pipeline/video_encode.h"
#include "codec/residual_coder.h"
#include "ibr/stopwatch.h"

namespace app {

namespace {

int RunVideoEncode(const SceneOptions& o, const VideoOptions& video, const std::string& out,
                   bool quiet) {
  auto scene = PrepareScene(o);
  if (!scene.ok()) return Fail(scene.status().message());
  Scene& s = *scene;
  const double px = static_cast<double>(s.path.poses[0].width) * s.path.poses[0].height;
  if (!quiet) fmt::print("frame type  possible%      bytes   PSNR_dB  render_ms  code_ms\n");
  auto observer = [&](size_t i, size_t, const codec::EncodedVideoFrame& e, double psnr) {
    const codec::VideoFrame& f = e.frame;
    const char type = f.key ? 'K' : f.anchor ? 'A' : f.warped ? 'W' : 'P';
    if (!quiet)
      fmt::print("{:5d}  {}  {:9.2f}  {:9d}  {:8.2f}  {:9.1f}  {:7.1f}\n", i, type,
                 100.0 * e.possibleHits / px, f.unit.size() + f.depth.size(), psnr, e.renderMs,
                 e.warpMs + e.codeMs);
    return true;
  };
  auto sum = EncodeVideoArchive(s, o, video, out, observer);
  if (!sum.ok()) return Fail(sum.status().message());
  const double pixels = px * static_cast<double>(sum->frames);
  fmt::print(
      "wrote {}: {} frames ({} warped, {} anchors), {} bytes, {:.4f} bits per pixel ({:.4f} of "
      "them depth), PSNR mean {:.2f} min {:.2f} dB{}; render {:.0f} ms, warp {:.0f} ms, AV1 "
      "{:.0f} ms\n",
      out, sum->frames, sum->warped, sum->anchors, sum->bytes, 8.0 * sum->bytes / pixels,
      8.0 * sum->depthBytes / pixels, sum->psnrSum / std::max<size_t>(1, sum->frames), sum->psnrMin,
      video.source == "final-image" ? " against the final images (the source)" : "", sum->renderMs,
      sum->warpMs, sum->codeMs);
  return 0;
}

}  // namespace

int RunEncode(const EncodeOptions& o) {
  const std::string coding = !o.coding.empty()       ? o.coding
                             : o.scene.maxError >= 0 ? "video"
                                                     : "paper";
  if (coding == "video") return RunVideoEncode(o.scene, o.video, o.out, o.quiet);
  if (coding != "paper") return Fail("--coding must be paper or video");
  const std::optional<codec::ResidualCoder> coder = codec::ResidualCoderFromName(o.residualCoder);
  if (!coder) return Fail("--residual-coder must be " + codec::ResidualCoderNames());
  auto scene = PrepareScene(o.scene);
  if (!scene.ok()) return Fail(scene.status().message());
  Scene& s = *scene;
  const int w = s.path.poses[0].width, h = s.path.poses[0].height;
  const bool bar = isatty(2);
  if (!o.quiet) fmt::print("frame type  refs     residual_px  resid%     bytes      ms\n");
  auto observer = [&](const EncodeProgress& p, const ibr::EncodedFrame& enc) {
    if (!o.quiet)
      fmt::print("{:5d}  {}  {:>7}  {:11d}  {:6.2f}  {:8d}  {:6.1f}\n", p.index,
                 enc.type == ibr::FrameType::kIFrame ? 'I' : 'P', ReferenceNames(enc.references()),
                 enc.residualPixels, 100.0 * enc.residualPixels / (static_cast<double>(w) * h),
                 p.bytes, p.ms);
    if (bar) {
      int done = static_cast<int>(40 * p.done / p.count);
      std::fprintf(stderr, "\r[%s%s] %zu/%zu", std::string(done, '#').c_str(),
                   std::string(40 - done, '.').c_str(), p.done, p.count);
      if (p.done == p.count) std::fprintf(stderr, "\n");
    }
    std::fflush(stdout);
    return true;
  };
  auto sum = EncodeArchive(s, o.scene, o.out, *coder, observer);
  if (!sum.ok()) return Fail(sum.status().message());
  const double pixels = static_cast<double>(w) * h * sum->frames;
  fmt::print(
      "wrote {}: {} frames ({} predicted), {} bytes, {:.4f} bits per pixel with I-frames, "
      "{:.4f} on predicted frames alone; encoded in {:.0f} ms\n",
      o.out, sum->frames, sum->predicted, sum->bytes, 8.0 * sum->bytes / pixels,
      sum->predicted ? 8.0 * sum->residualBytes / (static_cast<double>(w) * h * sum->predicted)
                     : 0.0,
      sum->encodeMs);
  return 0;
}

void AddEncodeCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<EncodeOptions>();
  auto* cmd = cli->add_subcommand("encode", "encode a camera path into an .ibrac archive");
  AddScene(cmd, &o->scene);
  std::vector<std::string> coders;
  for (const codec::ResidualCoderInfo& c : codec::kResidualCoders) coders.push_back(c.name);
  cmd->add_option("--residual-coder", o->residualCoder, codec::ResidualCoderNames())
      ->check(CLI::IsMember(coders));
  cmd->add_option("-o,--out", o->out, "output archive")->required();
  cmd->add_flag("--quiet", o->quiet, "summary only");
  AddVideo(cmd, &o->coding, &o->video);
  cmd->add_option("--lookahead", o->video.lookahead,
                  "video: libaom look-ahead frames (no warp then); 0: the low-delay coding "
                  "with the warp; default -1: 35 when no frame of the path moves by "
                  "--warp-min-degrees, else 0")
      ->check(CLI::Range(-1, 48));
  OnChosen(cmd, chosen, [o] { return RunEncode(*o); });
}

}  // namespace app
