#!/usr/bin/env bash
# Soak benchmark (issue 14): the synthetic street sequence at the length of KITTI 02 (4,661 frames) through
# cforb_run with the default and the sliding-window config, sampling resident memory and ms/frame every 100
# frames (--resource_every), then bench/soak_report.py for the bars and the gnuplot figure.
# Not a test: it takes tens of minutes. Run it niced on a quiet machine:
#   usage: bench/soak.sh <build-dir> <out-dir> [frames]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${1:?usage: bench/soak.sh <build-dir> <out-dir> [frames]}
OUT=${2:?usage: bench/soak.sh <build-dir> <out-dir> [frames]}
FRAMES=${3:-4661}
mkdir -p "$OUT"
# A private copy of the binary, so a rebuild during the soak cannot change the second run.
cp "$BUILD_DIR/tools/cforb_run" "$OUT/cforb_run"
# The render is cached in $OUT/cache (about 0.6 MB a frame).
COMMON=(--flagfile=configs/synthetic.flags --synth_frames="$FRAMES" --root="$OUT/cache" --resource_every=100
        --plots=false)
for config in default window; do
  extra=()
  [ "$config" = window ] && extra=(--flagfile=configs/ceres_window.flags)
  /usr/bin/time -v "$OUT/cforb_run" "${COMMON[@]}" "${extra[@]}" --out="$OUT/$config" \
    >"$OUT/$config.stdout" 2>"$OUT/$config.stderr"
done
python3 bench/soak_report.py "$OUT" default window
