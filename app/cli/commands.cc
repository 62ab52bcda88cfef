#include "app/cli/commands.h"

#include <exception>
#include <optional>

#include <tbb/global_control.h>

#include "app/cli/command_line.h"

namespace app {

int RunIbrac(int argc, char** argv) {
  CLI::App cli{"ibrac: image-based rendering acceleration and compression of medical volumes"};
  cli.require_subcommand(1);
  int threads = 0;
  cli.add_option("--threads", threads, "worker threads (0: all cores); results do not depend on it")
      ->check(CLI::Range(0, 1024));
  Runner chosen;
  for (auto add :
       {AddInfoCommand, AddRenderCommand, AddPathCommand, AddPhantomCommand, AddTfCommand,
        AddSimulateCommand, AddEncodeCommand, AddCompareCommand, AddSweepCommand, AddServeCommand,
        AddConnectCommand, AddDecodeCommand, AddVerifyCommand, AddDemoCommand})
    add(&cli, &chosen);
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli.exit(e) == 0 ? 0 : 2;  // --help; else a usage error: exit 2, as tools do
  }
  std::optional<tbb::global_control> limit;
  if (threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, threads);
  try {
    return chosen ? chosen() : 0;
  } catch (const std::exception& e) {  // what a library throws: the same one line
    return Fail(e.what());
  }
}

}  // namespace app
