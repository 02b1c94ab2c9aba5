#!/usr/bin/env bash
# The README's main command: installs the Debian packages, builds, and runs the embedded default job
# (a synthetic stereo street sequence with exact ground truth, generated once and cached, then evaluated).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
exec ./build/tools/cforb_run "$@"
