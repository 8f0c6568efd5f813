#!/usr/bin/env bash
# `humanfit register --manifest` writing where space runs out: under a file-size limit
# (ulimit -f, SIGXFSZ ignored so a write past it fails with EFBIG as a full disk fails with
# ENOSPC) and, when this process may mount one, on a 1 MB tmpfs. Each run fails every scan
# with a message naming the file it could not write, leaves no report.json (so no folder
# that a later run would take as complete) and no unfinished file; a rerun once there is
# room registers every scan.
# Usage: test_batch_full_disk.sh HUMANFIT MODEL PYTHON
# Exits 77 (skipped) without the default model; the tmpfs half is skipped, saying so, when
# mounting is not permitted.
set -euo pipefail
source "$(dirname "$0")/batch_fault_support.sh"
start_fault_test disk "$@"
cleanup() {
  if mountpoint -q "$WORK/tmpfs" 2> /dev/null; then umount "$WORK/tmpfs"; fi
  remove_work
}
trap cleanup EXIT
SCANS=3
make_scans "$SCANS"

# check_failed_cleanly OUTDIR LOG REASON: the run failed every scan, each with a message
# naming the output it could not write and REASON, and left no report.json and no
# unfinished file.
check_failed_cleanly() {
  grep -q "$SCANS of $SCANS scans failed" "$2" || { cat "$2"; fail "$1: not every scan failed"; }
  local i
  for ((i = 0; i < SCANS; i++)); do
    grep -E "failed .*scan$i\.ply: cannot write '[^']*/scan$i/[a-z_]+\.(ply|json|txt)'.*$3" "$2" > /dev/null \
      || { cat "$2"; fail "$1: no message for scan$i naming the file and '$3'"; }
    [ ! -e "$1/scan$i/report.json" ] || fail "$1/scan$i has a report.json"
  done
  [ -z "$(leftovers "$1")" ] || fail "unfinished files left in $1: $(leftovers "$1" | tr '\n' ' ')"
}

# A 200 KB file-size limit: the meshes (about 500 KB each) cannot be written.
status=0
(trap '' XFSZ; ulimit -f 200; register_batch "$WORK/limited" --jobs 2) > "$WORK/limited.log" 2>&1 || status=$?
[ "$status" -ne 0 ] || { cat "$WORK/limited.log"; fail "the file-size-limited run succeeded"; }
check_failed_cleanly "$WORK/limited" "$WORK/limited.log" "File too large"
grep -q "failed" "$WORK/limited/summary.csv" || fail "the limited run's summary.csv does not list the failures"
register_batch "$WORK/limited" --jobs 2 > "$WORK/rerun.log" 2>&1 || { cat "$WORK/rerun.log"; fail "the rerun without a limit"; }
grep -q "$SCANS registered, 0 resumed" "$WORK/rerun.log" || { cat "$WORK/rerun.log"; fail "the rerun did not register every scan"; }
check_finished "$WORK/limited" "$SCANS"
echo "file-size limit: every scan failed with 'File too large' and no report.json; the rerun registered all $SCANS"

# A 1 MB tmpfs: fills up during the first scan.
mkdir "$WORK/tmpfs"
if ! mount -t tmpfs -o size=1m humanfit-test "$WORK/tmpfs" 2> "$WORK/mount.log"; then
  echo "tmpfs: skipped (cannot mount one here: $(cat "$WORK/mount.log"))"
  exit 0
fi
status=0
register_batch "$WORK/tmpfs/out" --jobs 1 > "$WORK/full.log" 2>&1 || status=$?
[ "$status" -ne 0 ] || { cat "$WORK/full.log"; fail "the run on a full tmpfs succeeded"; }
check_failed_cleanly "$WORK/tmpfs/out" "$WORK/full.log" "No space left on device"
mount -o remount,size=32m "$WORK/tmpfs"
register_batch "$WORK/tmpfs/out" --jobs 1 > "$WORK/freed.log" 2>&1 || { cat "$WORK/freed.log"; fail "the rerun once space was freed"; }
grep -q "$SCANS registered, 0 resumed" "$WORK/freed.log" || { cat "$WORK/freed.log"; fail "the rerun did not register every scan"; }
check_finished "$WORK/tmpfs/out" "$SCANS"
echo "tmpfs: every scan failed with 'No space left on device' and no report.json; the rerun with room registered all $SCANS"
