#!/usr/bin/env bash
# Submits the array tasks INDICES (sbatch --array syntax: 0-11 or 3,7) of a sweep and a collect job that depends
# on them (afterok; cancelled if they fail, --kill-on-invalid-dep). Prints "ARRAY_JOB_ID COLLECT_JOB_ID".
#   bash scripts/slurm/submit_tasks.sh SWEEP_DIR INDICES [sbatch options for the array]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
sweep_dir=$(cd "$1" && pwd)
indices=$2
shift 2
sweep_tool=${CFORB_SWEEP:-$(cd "$here/../.." && pwd)/build/tools/cforb_sweep}
if [ ! -x "$sweep_tool" ]; then echo "error: $sweep_tool: no cforb_sweep executable (set CFORB_SWEEP)" >&2; exit 1; fi
mkdir -p "$sweep_dir/logs"
array=$(sbatch --parsable --array="$indices" --chdir="$sweep_dir" \
  --output="$sweep_dir/logs/slurm-%A_%a.log" --export=ALL,CFORB_SWEEP_DIR="$sweep_dir" "$@" \
  "$here/sweep_array.sbatch")
array=${array%%;*}
echo "$indices" >"$sweep_dir/logs/array-$array.tasks"  # what failed_tasks.sh checks the records against
collect=$(sbatch --parsable --dependency=afterok:"$array" --kill-on-invalid-dep=yes --chdir="$sweep_dir" \
  --output="$sweep_dir/logs/collect-%j.log" \
  --export=ALL,CFORB_SWEEP_DIR="$sweep_dir",CFORB_SWEEP="$sweep_tool",CFORB_COLLECT_FLAGS="${CFORB_COLLECT_FLAGS:-}" \
  "$here/collect.sbatch")
echo "${array} ${collect%%;*}"
