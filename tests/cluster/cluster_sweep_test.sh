#!/usr/bin/env bash
# The cluster path, end to end against the real engines (ctest label `cluster`): a sweep of 2 sequences x 2
# configurations (the synthetic street and KITTI 06, a few frames each) is run
#   1. here:         cforb_sweep --jobs=2
#   2. on Slurm:     a throwaway single-node cluster (scripts/slurm/local_cluster.sh: munged, slurmctld, slurmd),
#                    the array plus the dependent collect job; one task is killed on purpose (SIGKILL mid-sequence),
#                    so the collect job is cancelled; resubmit_failed.sh resubmits that task alone, from the
#                    scheduler's records, and its collect job runs
#   3. GNU parallel: scripts/parallel/run_sweep.sh, the same task killed, the same command resumes only it
# and every pose file and the pooled table must be byte-identical to the local run. Every daemon started is
# stopped by PID on exit, also on failure. It fails (never skips) when the engines are missing or a daemon does not
# start, with the daemon's own log lines. Without the KITTI data (and without CFORB_REQUIRE_DATA=1) the second
# sequence is the synthetic indoor world instead.
# Env: CFORB_TOOLS_DIR (the built tools), CFORB_SOURCE_DIR, CFORB_DATA_DIR; CFORB_CLUSTER_GRID (default
# "huber_px=0.5,2"; the docs' 3 x 2 sweep is "huber_px=0.5,1,2;window=0,5"); CFORB_CLUSTER_FULL=1 runs the full
# sequences instead (cforb_run's default 300-frame synthetic street from the usual cache, configs/kitti.flags'
# 51 frames of 06), which takes minutes; CFORB_CLUSTER_KEEP=1 keeps the folder.
set -euo pipefail
tools=${CFORB_TOOLS_DIR:?CFORB_TOOLS_DIR must name the built tools}
source_dir=${CFORB_SOURCE_DIR:-$(cd "$(dirname "$0")/../.." && pwd)}
grid=${CFORB_CLUSTER_GRID:-huber_px=0.5,2}
fail() {
  echo "FAIL: $*" >&2
  exit 1
}
for command in munged mungekey slurmctld slurmd sbatch squeue scontrol sinfo parallel python3; do
  command -v "$command" >/dev/null || fail "'$command' is missing: run scripts/install_deps.sh (slurm-wlm, munge, parallel)"
done
[ "$(id -u)" -eq 0 ] || fail "the local Slurm cluster needs root (slurmd runs the jobs)"

work=$(mktemp -d /tmp/cforb_cluster_test.XXXXXX)
# shellcheck source=../../scripts/slurm/local_cluster.sh
source "$source_dir/scripts/slurm/local_cluster.sh"
cleanup() {
  local status=$?
  cluster_stop
  if [ "$status" -eq 0 ] && [ "${CFORB_CLUSTER_KEEP:-0}" != 1 ]; then rm -rf "$work"; else echo "files kept in $work"; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM
phase_start=$SECONDS
phase() {
  echo "--- $1 (+$((SECONDS - phase_start)) s)"
}

# The two datasets: a few frames each, segments short enough to fit (or, with CFORB_CLUSTER_FULL=1, the full ones).
full=${CFORB_CLUSTER_FULL:-0}
if [ "$full" = 1 ]; then
  printf -- '--dataset=synthetic\n--sequences=00\n' >"$work/synth.flags"
else
  cat >"$work/synth.flags" <<EOF
--dataset=synthetic
--synth_preset=street
--root=$work/cache
--synth_frames=8
--sequences=00
--eval_lengths=1,2,4
--eval_step=1
EOF
fi
data=${CFORB_DATA_DIR:-}
if [ -n "$data" ] && [ -d "$data/kitti/sequences/06" ]; then
  if [ "$full" = 1 ]; then
    { grep -v '^--root=' "$source_dir/configs/kitti.flags"; echo "--root=$data/kitti"; } >"$work/kitti.flags"
  else
    cat >"$work/kitti.flags" <<EOF
--dataset=kitti
--root=$data/kitti
--sequences=06
--max_frames=6
--eval_lengths=1,2,4
--eval_step=1
EOF
  fi
  second=$work/kitti.flags
elif [ "${CFORB_REQUIRE_DATA:-0}" = 1 ]; then
  fail "CFORB_REQUIRE_DATA=1 but CFORB_DATA_DIR='$data' has no kitti/sequences/06"
else
  echo "note: no KITTI data in CFORB_DATA_DIR; the second sequence is the synthetic indoor world"
  sed 's/--synth_preset=street/--synth_preset=indoor/' "$work/synth.flags" >"$work/indoor.flags"
  if [ "$full" = 1 ]; then echo "--synth_preset=indoor" >>"$work/indoor.flags"; fi
  second=$work/indoor.flags
fi
sweep_flags=(--grid="$grid" --datasets="$work/synth.flags,$second" --plots=false)

# Job 1 (the second dataset under the first configuration) is killed by SIGKILL once per engine, after it wrote
# its first pose row: the wrapper stands in for cforb_run in that engine's job list.
victim=1
cat >"$work/kill_once.sh" <<EOF
#!/usr/bin/env bash
engine=\$(basename "\$(dirname "\$(dirname "\${1#--flagfile=}")")")
if [[ "\$1" == *"/flags/000$victim.flags" ]] && mkdir "$work/killed_\$engine" 2>/dev/null; then
  out=\$(sed -n 's/^--out=//p' "\${1#--flagfile=}")
  seq=\$(sed -n 's/^--sequences=//p' "\${1#--flagfile=}")
  "$tools/cforb_run" "\$@" &
  run=\$!
  for _ in \$(seq 1 600); do
    [ "\$(cat "\$out/\$seq.txt" 2>/dev/null | wc -l)" -ge 1 ] && break
    sleep 0.05
  done
  kill -KILL "\$run" 2>/dev/null || true
  wait "\$run" 2>/dev/null || true
  echo "killed after \$(cat "\$out/\$seq.txt" 2>/dev/null | wc -l) pose rows" >"$work/killed_\$engine/rows"
  kill -KILL \$\$
fi
exec "$tools/cforb_run" "\$@"
EOF
chmod +x "$work/kill_once.sh"

# Every long step is bounded well inside ctest's timeout, so a hang still ends in cleanup (ctest's own kill
# would not run the trap).
limit=$((full == 1 ? 7200 : 150))
phase "local: cforb_sweep --jobs=2"
timeout "$limit" "$tools/cforb_sweep" "${sweep_flags[@]}" --jobs=2 --out="$work/local" >"$work/local.txt" 2>"$work/local.err" ||
  fail "local sweep: $(tail -n 1 "$work/local.err")"
jobs=$(wc -l <"$work/local/jobs.txt")
cat "$work/local.txt"

# Waits until none of the given Slurm jobs is pending or running.
wait_slurm() {
  for _ in $(seq 1 $((full == 1 ? 7200 : 240))); do
    [ -z "$(squeue -h -r -j "$1" -o %i 2>/dev/null)" ] && return 0
    sleep 0.5
  done
  squeue -r -j "$1" >&2 || true
  fail "Slurm jobs $1 still queued after $((full == 1 ? 3600 : 120)) s"
}
task_state() {  # the JobState of every task of array job $1, "index=state" sorted
  scontrol -o show job "$1" | tr ' ' '\n' | awk -F= '$1 == "ArrayTaskId" { id = $2 } $1 == "JobState" { print id "=" $2 }' |
    sort -n | paste -sd' ' -
}
job_state() {
  scontrol -o show job "$1" | tr ' ' '\n' | sed -n 's/^JobState=//p'
}

phase "slurm: start munged, slurmctld, slurmd"
cluster_start "$work/cluster" || fail "the local Slurm cluster did not start (the daemon's log is above)"
sinfo
phase "slurm: submit the array and the collect job"
"$tools/cforb_sweep" "${sweep_flags[@]}" --action=jobs --cforb_run="$work/kill_once.sh" --out="$work/slurm" \
  2>"$work/slurm.err" >/dev/null || fail "cforb_sweep --action=jobs: $(tail -n 1 "$work/slurm.err")"
export CFORB_SWEEP="$tools/cforb_sweep" CFORB_COLLECT_FLAGS=--plots=false
read -r array collect < <(bash "$source_dir/scripts/slurm/submit.sh" "$work/slurm") || true
[ -n "${collect:-}" ] || fail "submit.sh did not print the array and collect job ids"
echo "array job $array, collect job $collect"
wait_slurm "$array,$collect"
echo "tasks: $(task_state "$array"); collect: $(job_state "$collect")"
[ -f "$work/killed_slurm/rows" ] || fail "the victim task was not killed"
cat "$work/killed_slurm/rows"
failed=$(bash "$source_dir/scripts/slurm/failed_tasks.sh" "$array" "$work/slurm")
[ "$failed" = "$victim" ] || fail "failed tasks of $array are '$failed', expected '$victim' ($(task_state "$array"))"
[ "$(job_state "$collect")" = CANCELLED ] || fail "collect job $collect is $(job_state "$collect"), expected CANCELLED"
[ ! -e "$work/slurm/sweep.csv" ] || fail "the collect job ran although a task failed"
phase "slurm: resubmit the failed task"
read -r array2 collect2 < <(bash "$source_dir/scripts/slurm/resubmit_failed.sh" "$work/slurm" "$array") || true
[ -n "${collect2:-}" ] || fail "resubmit_failed.sh did not print the array and collect job ids"
echo "resubmitted array job $array2, collect job $collect2"
wait_slurm "$array2,$collect2"
echo "tasks: $(task_state "$array2"); collect: $(job_state "$collect2")"
[ "$(task_state "$array2")" = "$victim=COMPLETED" ] ||
  fail "the resubmission ran tasks '$(task_state "$array2")', expected only '$victim=COMPLETED'"
[ "$(job_state "$collect2")" = COMPLETED ] ||
  fail "collect job $collect2 is $(job_state "$collect2"): $(tail -n 1 "$work/slurm/logs/collect-$collect2.log")"
[ -z "$(bash "$source_dir/scripts/slurm/failed_tasks.sh" "$array2" "$work/slurm")" ] || fail "the resubmission failed"
cluster_stop

phase "GNU parallel: the job list, a task killed, resumed"
"$tools/cforb_sweep" "${sweep_flags[@]}" --action=jobs --cforb_run="$work/kill_once.sh" --out="$work/parallel" \
  2>"$work/parallel.err" >/dev/null || fail "cforb_sweep --action=jobs: $(tail -n 1 "$work/parallel.err")"
status=0
timeout "$limit" bash "$source_dir/scripts/parallel/run_sweep.sh" "$work/parallel" --jobs 2 2>"$work/parallel_run1.err" ||
  status=$?
[ "$status" -eq 1 ] || fail "the first parallel run exited $status, expected 1 (one job killed)"
[ ! -e "$work/parallel/sweep.csv" ] || fail "collected although a job failed"
cat "$work/killed_parallel/rows"
timeout "$limit" bash "$source_dir/scripts/parallel/run_sweep.sh" "$work/parallel" --jobs 2 >/dev/null \
  2>"$work/parallel_run2.err" ||
  fail "the resumed parallel run: $(tail -n 1 "$work/parallel_run2.err")"
# The joblog: one row per job of the first run, then exactly one more, the victim's (Seq is the line number).
log_rows=$(tail -n +2 "$work/parallel/parallel.joblog" | wc -l)
[ "$log_rows" -eq $((jobs + 1)) ] || fail "the joblog has $log_rows runs, expected $((jobs + 1))"
resumed=$(tail -n 1 "$work/parallel/parallel.joblog" | awk -F'\t' '{ print $1 "/" $7 "/" $8 }')
[ "$resumed" = "$((victim + 1))/0/0" ] || fail "the resumed run is seq/exit/signal '$resumed', expected '$((victim + 1))/0/0'"
head -n 1 "$work/parallel/parallel.joblog" | cut -f 1,7,8
tail -n +2 "$work/parallel/parallel.joblog" | cut -f 1,7,8

phase "compare with the local run"
compared=0
while IFS= read -r -d '' file; do
  relative=${file#"$work/local/"}
  for engine in slurm parallel; do
    cmp -s "$file" "$work/$engine/$relative" || fail "$engine/$relative differs from local/$relative"
  done
  compared=$((compared + 1))
done < <(find "$work/local/runs" \( -name '[0-9][0-9].txt' -o -name '[0-9][0-9]_tum.txt' \) -print0)
[ "$compared" -eq $((2 * jobs)) ] || fail "compared $compared pose files, expected $((2 * jobs))"
for table in sweep.csv sweep_sequences.csv; do
  for engine in slurm parallel; do
    cmp -s "$work/local/$table" "$work/$engine/$table" || fail "$engine/$table differs from local/$table"
  done
done
cat "$work/local/sweep.csv"
phase "passed: $jobs jobs per engine, $compared pose files and the pooled tables identical on all three"
