// `ibrac tf`: a transfer-function preset (or file) as JSON.
#include "app/cli/command_line.h"

#include <iostream>

#include "app/output/file_output.h"
#include "volume/transfer_function.h"

namespace app {

namespace {

ibr::Status PrintTransferFunction(const std::string& preset, const std::string& out) {
  IBR_ASSIGN_OR_RETURN(vol::TransferFunction tf, vol::LoadTransferFunction(preset));
  const std::string text = vol::TransferFunctionToJson(tf);
  if (out.empty()) {
    std::cout << text;
    return ibr::Status::Ok();
  }
  return WriteTextReplacing(out, text);
}

}  // namespace

void AddTfCommand(CLI::App* cli, Runner* chosen) {
  auto o = std::make_shared<std::pair<std::string, std::string>>();  // preset, output file
  auto* cmd = cli->add_subcommand("tf", "print a transfer-function preset (or file) as JSON");
  cmd->add_option("preset", o->first, "preset name or JSON file")->required();
  cmd->add_option("-o,--out", o->second, "output file (default: stdout)");
  OnChosen(cmd, chosen, [o] { return Exit(PrintTransferFunction(o->first, o->second)); });
}

}  // namespace app
