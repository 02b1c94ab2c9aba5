#!/usr/bin/env bash
# Submits a cforb_sweep job list to Slurm: one array task per line of SWEEP_DIR/jobs.txt, then the collect job
# with --dependency=afterok on the array. Prints "ARRAY_JOB_ID COLLECT_JOB_ID" on stdout.
#   bash scripts/slurm/submit.sh SWEEP_DIR [sbatch options for the array, e.g. --partition=short]
# Env: CFORB_SWEEP (default: build/tools/cforb_sweep of this checkout), CFORB_COLLECT_FLAGS (e.g. --plots=false).
# Task logs: SWEEP_DIR/logs/slurm-<array job>_<task>.log; collect log: SWEEP_DIR/logs/collect-<job>.log.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
if [ $# -lt 1 ]; then echo "usage: $0 SWEEP_DIR [sbatch options]" >&2; exit 2; fi
sweep_dir=$(cd "$1" && pwd)
shift
jobs_file="$sweep_dir/jobs.txt"
if [ ! -s "$jobs_file" ]; then echo "error: $jobs_file: missing or empty (run cforb_sweep --action=jobs)" >&2; exit 1; fi
count=$(wc -l <"$jobs_file")
bash "$here/submit_tasks.sh" "$sweep_dir" "0-$((count - 1))" "$@"
