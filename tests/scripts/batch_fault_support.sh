# Shared by the batch fault tests (tests/scripts/test_batch_*.sh HUMANFIT MODEL PYTHON3 ...),
# sourced first: the test's setup, small simulated scans, options that make a registration
# quick, and checks of output folders against registration_outputs.h's layout.

fail() { echo "FAILED: $*" >&2; exit 1; }

# start_fault_test NAME HUMANFIT MODEL PYTHON: sets HUMANFIT, MODEL, PYTHON, SCRIPTS (this
# folder) and WORK (a fresh folder, removed on exit: the trap `remove_work`); exits 77
# (skipped) when the build has no default model.
start_fault_test() {
  HUMANFIT="$2"
  MODEL="$3"
  PYTHON="$4"
  SCRIPTS="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
  WORK="$(mktemp -d "${TMPDIR:-/tmp}/humanfit-batch-$1.XXXXXX")"
  trap remove_work EXIT
  if [ ! -f "$MODEL" ]; then
    echo "skipped: no default model at $MODEL"
    exit 77
  fi
}
remove_work() { rm -rf "$WORK"; }

# make_scans COUNT: WORK/scans/scan<i>.ply, random bodies of 1500 surface points with 1 mm
# noise, and WORK/scans/list.txt naming them.
make_scans() {
  mkdir -p "$WORK/scans"
  : > "$WORK/scans/list.txt"
  local i
  for ((i = 0; i < $1; i++)); do
    "$HUMANFIT" simulate "$MODEL" --random-pose $((i + 1)) --seed $((i + 1)) --points 1500 --noise-mm 1 \
      -o "$WORK/scans/scan$i.ply" > /dev/null || fail "simulate scan $i"
    rm -f "$WORK/scans/scan$i.truth.json" "$WORK/scans/scan$i.truth.txt"
    echo "scan$i.ply" >> "$WORK/scans/list.txt"
  done
}

# A quick registration: no spectral map, start hypotheses or limb search, one short fit on a
# 500-vertex working shape, no refinement, no preview, one thread (so results repeat bit for bit).
QUICK_CONFIG='{"hypotheses": false, "limb_search": false, "refine": false, "fit": {"stages": [{"name": "only", "iterations": 4}]},
               "preprocess": {"working_vertices": 500}}'

# batch_command OUTDIR [ARGS...]: sets BATCH_COMMAND to the command line of the quick batch
# of WORK/scans/list.txt into OUTDIR (run as "${BATCH_COMMAND[@]}" & its pid is humanfit's).
batch_command() {
  local outdir="$1"
  shift
  [ -f "$WORK/quick.json" ] || echo "$QUICK_CONFIG" > "$WORK/quick.json"
  BATCH_COMMAND=("$HUMANFIT" register --model "$MODEL" --manifest "$WORK/scans/list.txt" -o "$outdir"
                 --config "$WORK/quick.json" --init alignment --no-preview --threads 1 "$@")
}

# register_batch OUTDIR [ARGS...]: runs that batch.
register_batch() {
  batch_command "$@"
  "${BATCH_COMMAND[@]}"
}

OUTPUT_FILES="registered.ply fitted.ply params.json correspondences.txt error.ply report.json"

# folder_complete FOLDER: every output exists and report.json has a registration's status.
folder_complete() {
  local name
  for name in $OUTPUT_FILES; do [ -f "$1/$name" ] || return 1; done
  "$PYTHON" -c 'import json, sys; sys.exit(json.load(open(sys.argv[1]))["status"] not in ("ok", "suspect", "failed"))' \
    "$1/report.json" 2> /dev/null
}

# leftovers OUTDIR: the unfinished files of atomic writes (NAME.tmp-HEX) anywhere in OUTDIR.
leftovers() { find "$1" -name '*.tmp-*' 2> /dev/null; }

# check_finished OUTDIR COUNT: scan0..scan<COUNT-1> each have a complete folder, and no
# unfinished file is left anywhere.
check_finished() {
  local i
  for ((i = 0; i < $2; i++)); do folder_complete "$1/scan$i" || fail "$1/scan$i is not complete"; done
  [ -z "$(leftovers "$1")" ] || fail "unfinished files left in $1: $(leftovers "$1" | tr '\n' ' ')"
}

# check_same_results OUTDIR REFERENCE COUNT: each scan's folder equals the reference's, file
# for file (report.json without its times).
check_same_results() {
  local i
  for ((i = 0; i < $3; i++)); do
    "$PYTHON" "$SCRIPTS/compare_registrations.py" "$1/scan$i" "$2/scan$i" \
      || fail "$1/scan$i differs from the uninterrupted run's $2/scan$i"
  done
}

# summary_figures CSV: per row "scan status check mean_distance p95_distance ..." without the
# run-dependent columns (index, line, output_dir, seconds, message, resumed).
summary_figures() {
  "$PYTHON" - "$1" <<'PY'
import csv, sys
with open(sys.argv[1], newline="") as f:
    for row in csv.DictReader(f):
        for key in ("index", "line", "output_dir", "seconds", "message", "resumed"):
            row.pop(key, None)
        print(",".join(f"{k}={v}" for k, v in row.items()))
PY
}

# summary_column CSV COLUMN: that column's values, one per row.
summary_column() {
  "$PYTHON" -c 'import csv, sys; [print(r[sys.argv[2]]) for r in csv.DictReader(open(sys.argv[1], newline=""))]' "$1" "$2"
}
