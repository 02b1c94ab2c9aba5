#!/bin/bash
# One array task per line of a cforb_sweep job list: task i runs line i+1 of $CFORB_SWEEP_DIR/jobs.txt (written
# by `cforb_sweep --action=jobs --out=$CFORB_SWEEP_DIR`). Submitted by submit.sh / resubmit_failed.sh, which set
# --array, --output and CFORB_SWEEP_DIR.
#SBATCH --job-name=cforb_sweep
#SBATCH --cpus-per-task=2        # the frontend extracts left and right on two threads
#SBATCH --ntasks=1
#SBATCH --time=02:00:00
set -euo pipefail
: "${CFORB_SWEEP_DIR:?CFORB_SWEEP_DIR must name the sweep folder}"
: "${SLURM_ARRAY_TASK_ID:?not an array task}"
line=$(sed -n "$((SLURM_ARRAY_TASK_ID + 1))p" "$CFORB_SWEEP_DIR/jobs.txt")
if [ -z "$line" ]; then
  echo "error: $CFORB_SWEEP_DIR/jobs.txt has no line $((SLURM_ARRAY_TASK_ID + 1)) (array task $SLURM_ARRAY_TASK_ID)" >&2
  exit 1
fi
echo "task $SLURM_ARRAY_TASK_ID on $(hostname): $line"
exec bash -c "$line"
