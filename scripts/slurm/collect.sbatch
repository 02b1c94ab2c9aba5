#!/bin/bash
# The pooled table of a finished sweep: `cforb_sweep --action=collect`. Submitted by submit.sh and
# resubmit_failed.sh with --dependency=afterok on the array, so it runs only when every task succeeded.
#SBATCH --job-name=cforb_collect
#SBATCH --cpus-per-task=1
#SBATCH --ntasks=1
#SBATCH --time=00:30:00
set -euo pipefail
: "${CFORB_SWEEP_DIR:?CFORB_SWEEP_DIR must name the sweep folder}"
: "${CFORB_SWEEP:?CFORB_SWEEP must name the cforb_sweep executable}"
exec "$CFORB_SWEEP" --action=collect --out="$CFORB_SWEEP_DIR" ${CFORB_COLLECT_FLAGS:-}
