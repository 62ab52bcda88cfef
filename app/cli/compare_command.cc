// `ibrac compare` and `ibrac sweep`: the evaluation (app/eval/compare.h).
#include "app/cli/command_line.h"

#include "app/eval/compare.h"

namespace app {

void AddCompareCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<CompareOptions>();
  auto* cmd = cli->add_subcommand(
      "compare", "ibrac at several settings against MPEG-1, H.264 and HEVC on the same frames");
  AddScene(cmd, &o->scene);
  cmd->add_option("--out", o->out, "output folder (results.json, results.md)")->required();
  cmd->add_option("--x264-crf", o->x264Crf, "x264 CRF values");
  cmd->add_option("--x265-crf", o->x265Crf, "x265 CRF values");
  cmd->add_option("--rgb-crf", o->rgbCrf, "CRF values of the RGB (4:4:4) x264 and x265 runs");
  cmd->add_option("--x264-zerolatency-crf", o->x264ZerolatencyCrf,
                  "x264 zerolatency (streaming) CRF values");
  cmd->add_option("--codecs", o->codecs, "video codecs to run")
      ->check(CLI::IsMember({"mpeg1",
                             "x264",
                             "x265",
                             "x264-zerolatency",
                             "x264-rgb",
                             "x265-rgb",
                             "av1",
                             "av1-444",
                             "av1-444-screen",
                             "av1-lowdelay",
                             "av1-realtime",
                             "svt-av1",
                             "svt-av1-lowdelay",
                             "video",
                             "video-lowdelay",
                             "video-stream",
                             "video-nowarp",
                             "video-exact",
                             "video-final-image",
                             "video-error-bound",
                             "jpeg-ls"}));
  cmd->add_option(
         "--jpegls-near", o->jpeglsNear,
         "NEAR values of the JPEG-LS (CharLS) intra baseline (0: lossless), and the bounds "
         "of video-error-bound")
      ->check(CLI::Range(0, 64));
  cmd->add_option("--av1-crf", o->av1Crf, "libaom AV1 CRF values");
  cmd->add_option("--svt-crf", o->svtCrf, "SVT-AV1 CRF values");
  cmd->add_option("--video-quality", o->videoQuality,
                  "qualities of ibrac's video coding (AV1 quantizer 0..63)");
  cmd->add_flag("--default-setting-only", o->defaultSettingOnly, "only ibrac's default setting");
  cmd->add_flag("--error-bound-only", o->errorBoundOnly,
                "only ibrac's error-bounded settings (max error 0, 4, 8, 16)");
  cmd->add_flag("--quiet", o->quiet, "summary only");
  OnChosen(cmd, chosen, [o] { return RunCompare(*o); });
}

void AddSweepCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<SweepOptions>();
  auto* cmd = cli->add_subcommand(
      "sweep", "every speed/accuracy and bits/quality knob, one at a time, measured as a curve");
  AddScene(cmd, &o->scene);
  cmd->add_option("--out", o->out, "output folder (o->json, o->md)")->required();
  cmd->add_option("--sizes", o->sizes, "image sides to sweep");
  OnChosen(cmd, chosen, [o] { return RunSweep(*o); });
}

}  // namespace app
