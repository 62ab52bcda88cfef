// The ibrac command line: subcommands info, render, path, phantom, tf, demo.
#pragma once

namespace app {
// Runs the command line; returns the process exit code (0 ok, 1 a failed command, 2 bad usage).
// Errors print one line on stderr.
int RunIbrac(int argc, char** argv);
}  // namespace app
