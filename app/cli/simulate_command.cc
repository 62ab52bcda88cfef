// `ibrac simulate`: the method in memory, checked and measured (app/eval/simulate.h).
#include "app/cli/command_line.h"

#include "app/eval/simulate.h"

namespace app {

void AddSimulateCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<SimulateOptions>();
  auto* cmd = cli->add_subcommand(
      "simulate",
      "encode a path in memory, decode it without the volume, check bit-exactness, "
      "measure residual, PSNR and speed against full R_M renders");
  AddScene(cmd, &o->scene);
  cmd->add_option("--out", o->out, "write final frames and plate1.png here");
  cmd->add_option("--json", o->json, "write per-frame figures as JSON");
  cmd->add_flag("--quiet", o->quiet, "summary only");
  cmd->add_option("--dump", o->dump, "write the encoded sequence as a raw dump (tests)");
  cmd->add_option("--archive", o->archive,
                  "also write an .ibrac archive, then decode it from the file and check it");
  OnChosen(cmd, chosen, [o] { return RunSimulate(*o); });
}

}  // namespace app
