#!/usr/bin/env bash
# A manifest whose entries include a missing file, an empty one, a truncated binary PLY,
# one with non-finite coordinates, one whose header declares two billion vertices and a
# folder: each of those ends as failed with a message naming it, and the two good scans
# beside them register in the same run.
# Usage: test_batch_bad_entries.sh HUMANFIT MODEL PYTHON
# Exits 77 (skipped) without the default model.
set -euo pipefail
source "$(dirname "$0")/batch_fault_support.sh"
start_fault_test bad "$@"
make_scans 2
cd "$WORK/scans"
: > empty.ply
head -c 3000 scan0.ply > truncated.ply
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\nnan 1 0\n0 inf 1\n' > nonfinite.ply
printf 'ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n' > huge.ply
mkdir folder.ply
BAD="missing empty truncated nonfinite huge folder"
{ echo scan0.ply; for name in $BAD; do echo "$name.ply"; done; echo scan1.ply; } > list.txt

status=0
register_batch "$WORK/out" --jobs 2 > "$WORK/run.log" 2>&1 || status=$?
[ "$status" -ne 0 ] || { cat "$WORK/run.log"; fail "a batch with failed scans exited 0"; }
grep -q "2 registered, 0 resumed (complete before this run), 6 failed" "$WORK/run.log" || { cat "$WORK/run.log"; fail "counts"; }
"$PYTHON" - "$WORK/out/summary.csv" $BAD <<'PY' || fail "the summary's rows"
import csv, sys
rows = {r["scan"].rsplit("/", 1)[-1]: r for r in csv.DictReader(open(sys.argv[1], newline=""))}
problems = []
for name in sys.argv[2:]:
    row = rows[name + ".ply"]
    if row["status"] != "failed" or name + ".ply" not in row["message"]:
        problems.append(f"{name}.ply: status {row['status']}, message '{row['message']}'")
    else:
        print(f"{name}.ply: failed: {row['message']}")
for name in ("scan0.ply", "scan1.ply"):
    if rows[name]["status"] != "registered" or rows[name]["mean_distance"] == "":
        problems.append(f"{name}: status {rows[name]['status']}")
for problem in problems:
    print("FAILED:", problem)
sys.exit(1 if problems else 0)
PY
for name in $BAD; do [ ! -e "$WORK/out/$name/report.json" ] || fail "$name has a report.json"; done
check_finished "$WORK/out" 2
echo "the 6 bad entries failed with their messages; scan0 and scan1 registered"
