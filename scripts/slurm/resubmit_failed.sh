#!/usr/bin/env bash
# Resubmits only the tasks of a finished sweep array that did not complete (failed_tasks.sh), with a new collect
# job that depends on them. Prints "ARRAY_JOB_ID COLLECT_JOB_ID" of the resubmission, or nothing when every task
# completed. Task indices are line indices of jobs.txt, so a resubmission of a resubmission works the same way.
#   bash scripts/slurm/resubmit_failed.sh SWEEP_DIR ARRAY_JOB_ID [sbatch options]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
if [ $# -lt 2 ]; then echo "usage: $0 SWEEP_DIR ARRAY_JOB_ID [sbatch options]" >&2; exit 2; fi
sweep_dir=$1
array=$2
shift 2
failed=$(bash "$here/failed_tasks.sh" "$array" "$sweep_dir")
if [ -z "$failed" ]; then
  echo "resubmit_failed: every task of array job $array completed; nothing to resubmit" >&2
  exit 0
fi
echo "resubmit_failed: array job $array: tasks $failed did not complete; resubmitting only those" >&2
bash "$here/submit_tasks.sh" "$sweep_dir" "$failed" "$@"
