// `ibrac demo`: the main job on the bundled default.
#include "app/cli/command_line.h"

#include <filesystem>

#include <fmt/core.h>

#include "app/eval/simulate.h"

namespace app {

namespace fs = std::filesystem;

namespace {

struct DemoOptions {
  std::string volume = kDefaultVolume;
  std::string out;
  int frames = 120;
};

// The main job: encode a 120-frame orbit of the sample MR head into an archive (rendering every
// frame fully too, for PSNR and speed), decode the archive without the volume, check every
// frame bit for bit, and draw the Plate 1 contact sheet.
int RunDemo(const DemoOptions& demo) {
  SimulateOptions s;
  s.scene.volume = demo.volume;
  s.scene.frames = demo.frames;
  s.out = demo.out;
  s.json = (fs::path(demo.out) / "frames.json").string();
  s.archive = (fs::path(demo.out) / "head.ibrac").string();
  std::error_code ec;
  fs::create_directories(demo.out, ec);
  fmt::print(
      "ibrac demo: {} frames of {} at 512x512 -> {} (final frames, plate1.png: "
      "I-frame | extracted | residual)\n",
      s.scene.frames, s.scene.volume, s.archive);
  return RunSimulate(s);
}

}  // namespace

void AddDemoCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<DemoOptions>();
  auto* cmd = cli->add_subcommand(
      "demo",
      "the main job: encode a 120-frame orbit of the sample MR head into an archive, decode it "
      "without the volume (bit-exact check, residual, PSNR, bits, speed-ups, plate1.png)");
  cmd->add_option("--out", o->out, "output folder")->default_val("out/demo");
  cmd->add_option("--frames", o->frames, "frames")->default_val(120);
  OnChosen(cmd, chosen, [o] { return RunDemo(*o); });
}

}  // namespace app
