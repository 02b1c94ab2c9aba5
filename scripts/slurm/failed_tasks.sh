#!/usr/bin/env bash
# Prints the array task indices of a finished array job that did not complete (FAILED, CANCELLED, TIMEOUT,
# NODE_FAIL, OUT_OF_MEMORY, ...), comma-separated, from the scheduler's own records: sacct where the cluster keeps
# accounting, else slurmctld's job table (scontrol, which keeps finished jobs for MinJobAge seconds). Prints
# nothing when every task completed; fails while tasks are still pending or running.
#   bash scripts/slurm/failed_tasks.sh ARRAY_JOB_ID
set -euo pipefail
array=$1
if [ -n "$(squeue -h -r -j "$array" -o %i 2>/dev/null)" ]; then
  echo "error: array job $array still has pending or running tasks (squeue -j $array)" >&2
  exit 1
fi
# "index state" per task.
if states=$(sacct -n -X -P -j "$array" --format=JobID,State 2>/dev/null) && [ -n "$states" ]; then
  states=$(echo "$states" | awk -F'|' -v a="$array" '$1 ~ "^"a"_[0-9]+$" { sub("^"a"_", "", $1); print $1, $2 }')
else
  states=$(scontrol -o show job "$array" 2>/dev/null | tr ' ' '\n' |
    awk -F= '$1 == "ArrayTaskId" { id = $2 } $1 == "JobState" { print id, $2 }')
fi
if [ -z "$states" ]; then
  echo "error: no record of array job $array (neither sacct nor scontrol show job knows it)" >&2
  exit 1
fi
echo "$states" | awk '$2 != "COMPLETED" { print $1 }' | sort -n | paste -sd, -
