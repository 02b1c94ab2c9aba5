#!/usr/bin/env bash
# Soak benchmark (issue 14): the synthetic street sequence at the length of KITTI 02 (4,661 frames) through
# cforb_run with the default and the sliding-window config, sampling resident memory and ms/frame every 100
# frames (--resource_every=100), then bench/soak_report.py for the bars and the gnuplot figure OUT/soak.png.
# Not a test: it takes most of an hour on a loaded 2-core machine (the render alone about 50 min there). The
# default run renders the sequence into OUT/cache (about 0.6 MB a frame, 2.8 GB); the window run starts once the
# render is in place, so the two configs then run side by side (one core each).
# SOAK_CACHE=DIR reuses a render already cached there (e.g. ~/.cache/cforb/synthetic, which holds 1,000 frames
# after the docs' runs of configs/synthetic.flags).
#   usage: [SOAK_CACHE=DIR] bench/soak.sh <build-dir> <out-dir> [frames]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${1:?usage: bench/soak.sh <build-dir> <out-dir> [frames]}
OUT=${2:?usage: bench/soak.sh <build-dir> <out-dir> [frames]}
FRAMES=${3:-4661}
mkdir -p "$OUT"
# A private copy of the binary, so a rebuild during the soak cannot change a run.
cp "$BUILD_DIR/tools/cforb_run" "$OUT/cforb_run"
CACHE=${SOAK_CACHE:-$OUT/cache}
COMMON=(--flagfile=configs/synthetic.flags --synth_frames="$FRAMES" --root="$CACHE" --resource_every=100
        --plots=false)
run() {  # run <name> [extra flags]
  local name=$1
  shift
  /usr/bin/time -v "$OUT/cforb_run" "${COMMON[@]}" "$@" --out="$OUT/$name" >"$OUT/$name.stdout" 2>"$OUT/$name.stderr"
}
run default &
default_pid=$!
until [ -d "$CACHE/street_f${FRAMES}_s1_n1" ]; do
  kill -0 "$default_pid" 2>/dev/null || break
  sleep 10
done
run window --flagfile=configs/ceres_window.flags
wait "$default_pid"
python3 bench/soak_report.py "$OUT" default window
