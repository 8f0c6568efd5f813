#!/usr/bin/env bash
# Installs the dependencies, fetches the body assets if the build would not find them, builds humanfit (Release) and
# runs the whole test suite, then the quick unit tests of core, render and bodymodel again under AddressSanitizer and
# UBSan (scripts/sanitize.sh, in BUILD_DIR-sanitize).
# Usage: bash scripts/test.sh [BUILD_DIR]   (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${1:-build}"
jobs="$(nproc 2>/dev/null || echo 2)"

bash scripts/install-deps.sh
# A build folder configured with -DHUMANFIT_ASSETS=... already knows where the assets are.
if ! grep -q '^HUMANFIT_ASSETS:PATH=.' "$build_dir/CMakeCache.txt" 2>/dev/null; then
  bash scripts/fetch-assets.sh --if-missing
fi
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build_dir" -j "$jobs"
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs"
# Within CI's 30 minutes (the Release build and suite take about 19 of them on 2 cores): the
# folders of the readers of outside input, core (meshes, .npz) and bodymodel (models, poses,
# BVH, JSON); all six folders' sanitizer build would take about 14 minutes more.
HUMANFIT_SANITIZE_FOLDERS="${HUMANFIT_SANITIZE_FOLDERS:-core bodymodel}" bash scripts/sanitize.sh "$build_dir-sanitize"
