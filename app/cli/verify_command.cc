// `ibrac verify`: every frame of an archive against R_M's full render of it.
#include "app/cli/command_line.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <fmt/core.h>

#include "app/output/error_line.h"
#include "app/pipeline/scene_setup.h"
#include "codec/archive.h"
#include "codec/archive_decoder.h"
#include "ibr/image_metrics.h"
#include "volume/transfer_function.h"

namespace app {

namespace {

int RunVerify(const std::string& archive, const std::string& volume) {
  auto reader = codec::ArchiveReader::Open(archive);
  if (!reader.ok()) return Fail(reader.status().message());
  const codec::ArchiveReader& r = **reader;
  auto scene = PrepareSceneFromMeta(volume, r.header().metaJson);
  if (!scene.ok()) return Fail(scene.status().message());
  codec::ArchiveDecoder decoder(r);
  double sum = 0, minimum = std::numeric_limits<double>::infinity();
  int finite = 0, worst = 0;
  fmt::print("frame type  PSNR_dB\n");
  for (size_t k = 0; k < r.frameCount(); ++k) {
    auto final = decoder.DecodeFrame(k);
    if (!final.ok()) return Fail(fmt::format("frame {}: {}", k, final.status().message()));
    ibr::Frame truth(final->camera);
    scene->caster->RenderFrame(&truth);
    double psnr = ibr::Psnr(*final, truth);
    worst = std::max(worst, ibr::MaxChannelError(*final, truth));
    fmt::print("{:5d}  {}  {:8.2f}\n", r.frame(k).frameIndex, FrameTypeName(r.frame(k)), psnr);
    minimum = std::min(minimum, psnr);
    if (std::isfinite(psnr)) {
      sum += psnr;
      ++finite;
    }
  }
  if (!r.complete())
    std::fprintf(stderr, "ibrac: %s: %s\n", archive.c_str(), r.damage().message().c_str());
  fmt::print(
      "PSNR against full R_M renders over {} frames: min {:.2f} dB, mean {:.2f} dB (over the "
      "{} frames that differ at all); max error {}\n",
      r.frameCount(), minimum, finite ? sum / finite : std::numeric_limits<double>::infinity(),
      finite, worst);
  return r.complete() ? 0 : 1;
}

}  // namespace

void AddVerifyCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<std::pair<std::string, std::string>>();  // archive, volume
  auto* cmd = cli->add_subcommand(
      "verify", "re-render every frame of an archive with R_M and report PSNR per frame");
  cmd->add_option("archive", o->first, "an .ibrac archive")->required();
  cmd->add_option("volume", o->second, "the volume it was encoded from")->required();
  OnChosen(cmd, chosen, [o] { return RunVerify(o->first, o->second); });
}

}  // namespace app
