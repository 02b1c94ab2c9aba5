#!/usr/bin/env bash
# Prints the array task indices of a finished array job that did not complete (FAILED, CANCELLED, TIMEOUT,
# NODE_FAIL, OUT_OF_MEMORY, never started, ...), comma-separated. What completed comes from the scheduler's own
# records: sacct where the cluster keeps accounting, else slurmctld's job table (scontrol, which keeps finished
# jobs for MinJobAge seconds). What was submitted comes from SWEEP_DIR/logs/array-<id>.tasks (written by
# submit_tasks.sh), because Slurm keeps no per-task record of tasks cancelled before they started. Prints nothing
# when every task completed; fails while tasks are still pending or running.
#   bash scripts/slurm/failed_tasks.sh ARRAY_JOB_ID [SWEEP_DIR]
set -euo pipefail
array=$1
sweep_dir=${2:-}
if [ -n "$(squeue -h -r -j "$array" -o %i 2>/dev/null)" ]; then
  echo "error: array job $array still has pending or running tasks (squeue -j $array)" >&2
  exit 1
fi
# "index state" per task that has its own record (4294967294 is Slurm's NO_VAL: the record of tasks never split off).
if states=$(sacct -n -X -P -j "$array" --format=JobID,State 2>/dev/null) && [ -n "$states" ]; then
  states=$(echo "$states" | awk -F'|' -v a="$array" '$1 ~ "^"a"_[0-9]+$" { sub("^"a"_", "", $1); print $1, $2 }')
else
  states=$(scontrol -o show job "$array" 2>/dev/null | tr ' ' '\n' |
    awk -F= '$1 == "ArrayTaskId" { id = $2 } $1 == "JobState" { print id, $2 }')
fi
states=$(echo "$states" | awk '$1 ~ /^[0-9]+$/ && $1 != 4294967294')
tasks_file="$sweep_dir/logs/array-$array.tasks"
if [ -n "$sweep_dir" ] && [ -f "$tasks_file" ]; then
  # Every submitted index (spec "0-11" or "1,3-5") that has no COMPLETED record.
  tr ',' '\n' <"$tasks_file" | awk -F- 'NF == 1 { print $1 } NF == 2 { for (i = $1; i <= $2; i++) print i }' |
    sort -n | while read -r i; do
      echo "$states" | awk -v i="$i" '$1 == i && $2 == "COMPLETED" { found = 1 } END { exit !found }' || echo "$i"
    done | paste -sd, -
  exit 0
fi
if [ -z "$states" ]; then
  echo "error: no record of array job $array (neither sacct nor scontrol show job knows it)" >&2
  exit 1
fi
echo "$states" | awk '$2 != "COMPLETED" { print $1 }' | sort -n | paste -sd, -
