// What the subcommands of `ibrac` share: how one is registered (Add...Command, one file each),
// the option groups several take, and the one error style (app/output/error_line.h: a command
// returns its exit code, or an ibr::Status that Exit prints as one line).
#pragma once

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "app/output/error_line.h"
#include "ibr/status.h"
#include "ibr/vec.h"

namespace codec {
struct StoredFrame;
}

namespace app {

struct SurfaceOptions;
struct SceneOptions;
struct VideoOptions;

// The bundled default: the real MR head of Debian's mricron-data package.
inline constexpr const char* kDefaultVolume = "/usr/share/mricron/templates/ch2.nii.gz";

// What the subcommand on the command line runs, set while parsing (CLI11 calls the callback of
// the subcommand it parsed); it keeps the subcommand's options alive.
using Runner = std::function<int()>;
template <typename F>
void OnChosen(CLI::App* cmd, Runner* chosen, F run) {
  cmd->callback([chosen, run] { *chosen = run; });
}

// 0, or the status's message as the one error line and 1.
int Exit(const ibr::Status& status);
// A bad option value (kInvalidArgument).
ibr::Status Usage(const std::string& message);

// A stored frame's type as info and verify print it: I, P (the paper's coding); K key, A anchor,
// W warped, V plain (the video coding).
std::string FrameTypeName(const codec::StoredFrame& frame);

// "WxH" with sides in 1..kMaxImageSide; "x,y,z".
bool ParseSize(const std::string& s, int* w, int* h);
bool ParseVec(const std::string& s, ibr::Vec3* v);

// Options shared by simulate, encode, compare, sweep and serve: the scene, the path and the
// encoder's settings; and the coding with the video coding's knobs (encode and serve).
// --surface, --isosurface, --labels (render and every scene command).
void AddSurfaces(CLI::App* cmd, SurfaceOptions* o);
void AddScene(CLI::App* cmd, SceneOptions* o, bool volumeRequired = true);
void AddVideo(CLI::App* cmd, std::string* coding, VideoOptions* video);

// One per subcommand, each in its own file (info_command.cc, ...).
void AddInfoCommand(CLI::App* cli, Runner* chosen);
void AddRenderCommand(CLI::App* cli, Runner* chosen);
void AddPathCommand(CLI::App* cli, Runner* chosen);
void AddPhantomCommand(CLI::App* cli, Runner* chosen);
void AddTfCommand(CLI::App* cli, Runner* chosen);
void AddSimulateCommand(CLI::App* cli, Runner* chosen);
void AddEncodeCommand(CLI::App* cli, Runner* chosen);
void AddCompareCommand(CLI::App* cli, Runner* chosen);
void AddSweepCommand(CLI::App* cli, Runner* chosen);
void AddServeCommand(CLI::App* cli, Runner* chosen);
void AddConnectCommand(CLI::App* cli, Runner* chosen);
void AddDecodeCommand(CLI::App* cli, Runner* chosen);
void AddVerifyCommand(CLI::App* cli, Runner* chosen);
void AddDemoCommand(CLI::App* cli, Runner* chosen);

}  // namespace app
