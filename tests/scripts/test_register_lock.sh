#!/usr/bin/env bash
# Single-scan `humanfit register` into an OUTDIR whose lock another process holds (as a second
# run into the same folder would): it registers, says that it waits, writes nothing while
# the lock is held, and writes the whole folder once the lock is released.
# Usage: test_register_lock.sh HUMANFIT MODEL PYTHON
# Exits 77 (skipped) without the default model.
set -euo pipefail
source "$(dirname "$0")/batch_fault_support.sh"
start_fault_test lock "$@"
make_scans 1
echo "$QUICK_CONFIG" > "$WORK/quick.json"
mkdir -p "$WORK/out"
# The lock on descriptor 9, which the run must not inherit (flock belongs to the open file,
# so an inherited copy would keep holding it).
exec 9> "$WORK/out/.humanfit-lock"
flock 9
"$HUMANFIT" register --model "$MODEL" "$WORK/scans/scan0.ply" -o "$WORK/out" --config "$WORK/quick.json" \
  --init alignment --no-preview --threads 1 > "$WORK/run.log" 2>&1 9>&- &
run=$!
# Until the run says it waits (or ends): up to two minutes.
for ((tick = 0; tick < 1200; tick++)); do
  grep -q "is being written by" "$WORK/run.log" && break
  kill -0 "$run" 2>/dev/null || break
  sleep 0.1
done
grep -q "is being written by another process; waiting for it to finish" "$WORK/run.log" \
  || { cat "$WORK/run.log"; fail "the run did not wait for the folder's lock"; }
for file in $OUTPUT_FILES; do
  [ ! -e "$WORK/out/$file" ] || fail "$file was written while another process held the lock"
done
exec 9>&-
wait "$run" || { cat "$WORK/run.log"; fail "the run, once the lock was free"; }
for file in $OUTPUT_FILES; do
  [ -s "$WORK/out/$file" ] || fail "$file missing after the lock was released"
done
echo "the run waited for the lock and wrote its $(echo $OUTPUT_FILES | wc -w) files once it was free"
