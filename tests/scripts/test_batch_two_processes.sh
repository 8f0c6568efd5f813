#!/usr/bin/env bash
# Two `humanfit register --manifest` processes started together on the same manifest and
# OUTDIR (the same shard run twice by mistake): both finish without error, every scan is
# registered by exactly one of them (the other waits for its folder and resumes it), and
# every folder equals a lone run's.
# Usage: test_batch_two_processes.sh HUMANFIT MODEL PYTHON
# Exits 77 (skipped) without the default model.
set -euo pipefail
source "$(dirname "$0")/batch_fault_support.sh"
start_fault_test two "$@"
SCANS=6
make_scans "$SCANS"
register_batch "$WORK/alone" > "$WORK/alone.log" 2>&1 || { cat "$WORK/alone.log"; fail "the lone run"; }

register_batch "$WORK/shared" > "$WORK/first.log" 2>&1 &
first=$!
register_batch "$WORK/shared" > "$WORK/second.log" 2>&1 &
second=$!
wait "$first" || { cat "$WORK/first.log"; fail "the first process"; }
wait "$second" || { cat "$WORK/second.log"; fail "the second process"; }

# registered_by LOG: how many scans that process registered itself.
registered_by() { grep -oE '^[0-9]+ registered, [0-9]+ resumed' "$1" | grep -oE '^[0-9]+'; }
by_first=$(registered_by "$WORK/first.log")
by_second=$(registered_by "$WORK/second.log")
[ $((by_first + by_second)) -eq "$SCANS" ] \
  || { cat "$WORK/first.log" "$WORK/second.log"; fail "$by_first + $by_second scans registered, not $SCANS once each"; }
check_finished "$WORK/shared" "$SCANS"
check_same_results "$WORK/shared" "$WORK/alone" "$SCANS"
waits=$(cat "$WORK/first.log" "$WORK/second.log" | grep -c "is being written by process" || true)
echo "the two processes registered $by_first and $by_second of $SCANS scans, $waits waits for a locked folder;" \
  "every folder equals the lone run's"
