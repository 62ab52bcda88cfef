#!/usr/bin/env bash
# The main job on a fresh machine: install what is missing, build, and run ibrac's demo on the
# bundled default volume (the MR head of Debian's mricron-data).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build.sh
build/bin/ibrac demo "$@"
