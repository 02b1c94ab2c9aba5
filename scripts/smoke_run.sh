#!/usr/bin/env bash
# One short real-data run of <build-dir>/tools/cforb_run: the first 10 frames of KITTI 06, symlinked into a temp
# root (the data itself is never copied). Fails when cforb_run exits non-zero or its outputs are missing or short.
# Used by scripts/test.sh after the sanitizer build, so it must stay quick under ASan (a few seconds of frames).
#   usage: scripts/smoke_run.sh <build-dir> [frames]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${1:?usage: scripts/smoke_run.sh <build-dir> [frames]}
FRAMES=${2:-10}
RUN="$BUILD_DIR/tools/cforb_run"
DATA=${CFORB_DATA_DIR:-../shared/data}
SRC="$DATA/kitti/sequences/06"

if [ ! -d "$SRC/image_0" ]; then
  if [ "${CFORB_REQUIRE_DATA:-0}" = 1 ]; then echo "smoke_run: $SRC missing and CFORB_REQUIRE_DATA=1" >&2; exit 1; fi
  echo "smoke_run: $SRC missing, skipped"
  exit 0
fi
[ -x "$RUN" ] || { echo "smoke_run: $RUN not built" >&2; exit 1; }

TMP=$(mktemp -d "${TMPDIR:-/tmp}/cforb_smoke.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
SEQ="$TMP/kitti/sequences/06"
mkdir -p "$SEQ/image_0" "$SEQ/image_1" "$TMP/kitti/poses"
for ((i = 0; i < FRAMES; i++)); do
  name=$(printf '%06d.png' "$i")
  ln -s "$(cd "$SRC" && pwd)/image_0/$name" "$SEQ/image_0/$name"
  ln -s "$(cd "$SRC" && pwd)/image_1/$name" "$SEQ/image_1/$name"
done
cp "$SRC/calib.txt" "$SEQ/calib.txt"
head -n "$FRAMES" "$SRC/times.txt" >"$SEQ/times.txt"
head -n "$FRAMES" "$DATA/kitti/poses/06.txt" >"$TMP/kitti/poses/06.txt"

OUT="$TMP/out"
echo "smoke_run: $RUN on KITTI 06 frames 0-$((FRAMES - 1))"
# Short clip: the devkit's 100-800 m segments do not fit 10 frames, so evaluate on metre-scale segments.
set +e
"$RUN" --dataset=kitti --root="$TMP/kitti" --sequences=06 --out="$OUT" --jobs=1 \
  --eval_lengths=1,2,4 --eval_step=1 >"$TMP/stdout.log" 2>"$TMP/stderr.log"
rc=$?
set -e
fail() { echo "smoke_run: FAILED: $*" >&2; echo "--- stdout"; cat "$TMP/stdout.log"; echo "--- stderr"; cat "$TMP/stderr.log"; exit 1; }
[ "$rc" = 0 ] || fail "cforb_run exited $rc"
for f in 06.txt 06_tum.txt 06_frames.csv; do [ -s "$OUT/$f" ] || fail "missing or empty $OUT/$f"; done
rows=$(wc -l <"$OUT/06.txt")
[ "$rows" = "$FRAMES" ] || fail "$OUT/06.txt has $rows rows, expected $FRAMES"
# Every row: 12 finite numbers (awk treats nan/inf as strings, so the numeric test below rejects them).
awk 'NF != 12 { exit 1 } { for (i = 1; i <= NF; ++i) if ($i !~ /^-?[0-9.]+([eE][-+]?[0-9]+)?$/) exit 1 }' \
  "$OUT/06.txt" || fail "$OUT/06.txt has a row that is not 12 finite numbers"
csv_rows=$(($(wc -l <"$OUT/06_frames.csv") - 1))
[ "$csv_rows" = "$FRAMES" ] || fail "$OUT/06_frames.csv has $csv_rows data rows, expected $FRAMES"
echo "smoke_run: ok ($rows poses, $csv_rows frame rows)"
