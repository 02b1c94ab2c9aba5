#!/usr/bin/env bash
# Runs a cforb_sweep job list under GNU parallel, then collects it. The same command resumes: with --joblog and
# --resume-failed, parallel runs the lines the joblog has no record of and those recorded as failed (non-zero
# exit or a signal), and skips the ones that succeeded, so after a failure just run it again.
#   bash scripts/parallel/run_sweep.sh SWEEP_DIR [parallel options, e.g. --jobs 8 --sshloginfile nodes.txt]
# Joblog: SWEEP_DIR/parallel.joblog, job output: SWEEP_DIR/logs/parallel.log. Env: CFORB_SWEEP (default: build/tools/cforb_sweep of this checkout),
# CFORB_COLLECT_FLAGS (e.g. --plots=false). Exits non-zero (parallel's count of failed jobs) when a job failed,
# without collecting.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
if [ $# -lt 1 ]; then echo "usage: $0 SWEEP_DIR [parallel options]" >&2; exit 2; fi
sweep_dir=$(cd "$1" && pwd)
shift
sweep_tool=${CFORB_SWEEP:-$(cd "$here/../.." && pwd)/build/tools/cforb_sweep}
jobs_file="$sweep_dir/jobs.txt"
if [ ! -s "$jobs_file" ]; then echo "error: $jobs_file: missing or empty (run cforb_sweep --action=jobs)" >&2; exit 1; fi
mkdir -p "$sweep_dir/logs"
status=0
# Each job's output is kept in one piece (parallel's default --group), appended to SWEEP_DIR/logs/parallel.log.
parallel --will-cite --joblog "$sweep_dir/parallel.joblog" --resume-failed "$@" <"$jobs_file" \
  >>"$sweep_dir/logs/parallel.log" 2>&1 || status=$?
if [ "$status" -ne 0 ]; then
  echo "error: $status job(s) of $jobs_file failed (see $sweep_dir/parallel.joblog); run this again to resume" >&2
  exit "$status"
fi
# shellcheck disable=SC2086
"$sweep_tool" --action=collect --out="$sweep_dir" ${CFORB_COLLECT_FLAGS:-}
