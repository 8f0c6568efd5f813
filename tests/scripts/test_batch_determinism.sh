#!/usr/bin/env bash
# Repeatability of `humanfit register --manifest` on two small scans.
#   same-threads    with one thread per registration, --jobs 1 and --jobs 2 give identical
#                   outputs; with two threads, two runs and --jobs 1 and 2 give identical
#                   outputs (report.json without its times)
#   across-threads  one thread and two threads per registration agree within 1e-6 m
# PIPELINE quick (the default): preprocessing, a short chamfer fit from the alignment, one
# round of refinement, the self-check and the preview; full: the default pipeline (spectral
# map, start hypotheses, retries), about 200 s of CPU for same-threads.
# Usage: test_batch_determinism.sh HUMANFIT MODEL PYTHON same-threads|across-threads [quick|full]
# Exits 77 (skipped) without the default model.
set -euo pipefail
source "$(dirname "$0")/batch_fault_support.sh"
start_fault_test repeat "$@"
MODE="$4"
PIPELINE="${5:-quick}"
SCANS=2
make_scans "$SCANS"

case "$PIPELINE" in
  quick)
    echo '{"hypotheses": false, "limb_search": false, "fit": {"stages": [{"name": "only", "iterations": 4}]},
           "preprocess": {"working_vertices": 500}, "refinement": {"rounds": 1, "iterations_per_round": 2}}' \
      > "$WORK/config.json"
    PIPELINE_ARGS=(--config "$WORK/config.json" --init alignment)
    ;;
  full) PIPELINE_ARGS=(--no-preview) ;;
  *) fail "the pipeline must be quick or full, not '$PIPELINE'" ;;
esac

# full_batch OUTDIR THREADS JOBS: the pipeline on the scans.
full_batch() {
  "$HUMANFIT" register --model "$MODEL" --manifest "$WORK/scans/list.txt" -o "$1" "${PIPELINE_ARGS[@]}" \
    --threads "$2" --jobs "$3" > "$1.log" 2>&1 || { cat "$1.log"; fail "the run into $1"; }
}

case "$MODE" in
  same-threads)
    full_batch "$WORK/t1j1" 1 1
    full_batch "$WORK/t1j2" 1 2
    check_same_results "$WORK/t1j2" "$WORK/t1j1" "$SCANS"
    full_batch "$WORK/t2j1" 2 1
    full_batch "$WORK/t2j1again" 2 1
    full_batch "$WORK/t2j2" 2 2
    check_same_results "$WORK/t2j1again" "$WORK/t2j1" "$SCANS"
    check_same_results "$WORK/t2j2" "$WORK/t2j1" "$SCANS"
    echo "$PIPELINE pipeline: identical outputs for 1 thread (--jobs 1, 2) and for 2 threads (twice --jobs 1, --jobs 2)"
    ;;
  across-threads)
    full_batch "$WORK/t1" 1 1
    full_batch "$WORK/t2" 2 1
    for ((i = 0; i < SCANS; i++)); do
      "$PYTHON" "$SCRIPTS/compare_registrations.py" "$WORK/t1/scan$i" "$WORK/t2/scan$i" --within 1e-6 | tail -n 1 \
        || fail "scan$i: 1 and 2 threads differ by more than 1e-6"
    done
    echo "$PIPELINE pipeline: 1 and 2 threads agree within 1e-6"
    ;;
  *) fail "mode must be same-threads or across-threads, not '$MODE'" ;;
esac
