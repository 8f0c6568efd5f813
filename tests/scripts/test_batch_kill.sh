#!/usr/bin/env bash
# `humanfit register --manifest --jobs 2` killed with SIGKILL at pseudo-random moments (every
# second one at the first write after its moment) and rerun until it finishes, in rounds that each start from an empty OUTDIR, until KILLS
# kills have landed. After every kill, any folder holding a report.json is complete (a
# rerun takes exactly those as done). After every round, every scan has a complete folder,
# no unfinished file is left anywhere, every folder equals the uninterrupted run's file for
# file, and the last run's summary.csv lists every scan as registered with the figures of
# the uninterrupted run, those finished by earlier runs as resumed with their times.
# Usage: test_batch_kill.sh HUMANFIT MODEL PYTHON [KILLS [SCANS]]   (defaults 6 kills, 12 scans)
# Exits 77 (skipped) without the default model.
set -euo pipefail
source "$(dirname "$0")/batch_fault_support.sh"
start_fault_test kill "$@"
KILLS="${4:-6}"
SCANS="${5:-12}"

make_scans "$SCANS"
start=$(date +%s%N)
register_batch "$WORK/reference" --jobs 2 > "$WORK/reference.log" 2>&1 || { cat "$WORK/reference.log"; fail "the uninterrupted run"; }
duration_ms=$((($(date +%s%N) - start) / 1000000))
check_finished "$WORK/reference" "$SCANS"
summary_figures "$WORK/reference/summary.csv" > "$WORK/reference.figures"
echo "uninterrupted run: $SCANS scans in $duration_ms ms"

# state OUTDIR: complete folders, folders begun but not complete, unfinished files; fails
# when a folder holds a report.json but is not complete.
state() {
  local complete=0 begun=0 folder
  for folder in "$1"/scan*/; do
    [ -d "$folder" ] || continue
    if folder_complete "$folder"; then
      complete=$((complete + 1))
    else
      [ ! -e "$folder/report.json" ] || fail "$folder has a report.json but is not complete"
      if [ -n "$(find "$folder" -type f ! -name .humanfit-lock)" ]; then begun=$((begun + 1)); fi
    fi
  done
  echo "$complete complete, $begun begun, $(leftovers "$1" | wc -l) unfinished files"
}

RANDOM=21  # the same moments on every run of the test
kills=0
rounds=0
while [ "$kills" -lt "$KILLS" ]; do
  rounds=$((rounds + 1))
  outdir="$WORK/round$rounds"
  runs=0
  while true; do
    runs=$((runs + 1))
    if [ "$kills" -ge "$KILLS" ]; then
      register_batch "$outdir" --jobs 2 > "$WORK/last.log" 2>&1 || { cat "$WORK/last.log"; fail "round $rounds: the final rerun"; }
      break
    fi
    delay_ms=$((RANDOM * duration_ms / 32767))
    batch_command "$outdir" --jobs 2
    "${BATCH_COMMAND[@]}" > "$WORK/last.log" 2>&1 &
    pid=$!  # humanfit's own: a simple command in the background is exec'd in the forked shell
    sleep "$(awk -v ms="$delay_ms" 'BEGIN { printf "%.3f", ms / 1000 }')"
    # Every second kill waits, after the delay, for an output being written (an unfinished
    # file appearing), so that kills land inside writes too and not only between them.
    moment="at $delay_ms ms"
    if [ $((kills % 2)) -eq 1 ]; then
      moment="at $delay_ms ms or later, during a write"
      while kill -0 "$pid" 2> /dev/null && ! compgen -G "$outdir/*/*.tmp-*" > /dev/null; do :; done
    fi
    kill -KILL "$pid" 2> /dev/null || true
    status=0
    wait "$pid" 2> /dev/null || status=$?
    if [ "$status" -eq 0 ]; then break; fi  # it finished before the kill
    [ "$status" -eq 137 ] || { cat "$WORK/last.log"; fail "round $rounds run $runs exited with $status, not killed"; }
    kills=$((kills + 1))
    echo "kill $kills (round $rounds, run $runs) $moment: $(state "$outdir")"
  done
  check_finished "$outdir" "$SCANS"
  check_same_results "$outdir" "$WORK/reference" "$SCANS"
  summary_figures "$outdir/summary.csv" | diff "$WORK/reference.figures" - \
    || fail "round $rounds: the summary's figures differ from the uninterrupted run's"
  resumed=$(summary_column "$outdir/summary.csv" resumed | grep -c yes || true)
  if summary_column "$outdir/summary.csv" seconds | grep -qx '0.000'; then
    fail "round $rounds: a scan has 0 seconds in the summary"
  fi
  grep -q "$resumed resumed (complete before this run)" "$WORK/last.log" || { cat "$WORK/last.log"; fail "round $rounds: the output does not say $resumed resumed"; }
  echo "round $rounds: $runs runs, all $SCANS scans complete and equal to the uninterrupted run; the last run resumed $resumed"
done
echo "$kills kills in $rounds rounds; every round ended complete, with no unfinished file and the uninterrupted run's results"
