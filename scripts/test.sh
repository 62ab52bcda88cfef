#!/usr/bin/env bash
# Every test on a fresh machine: install what is missing, build, run ctest under Xvfb (VTK
# needs an X server for anything that opens an OpenGL context).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build.sh
cd build
xvfb-run -a -s "-screen 0 1280x1024x24" ctest --output-on-failure -j"$(nproc 2>/dev/null || echo 2)" "$@"
