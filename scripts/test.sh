#!/usr/bin/env bash
# Installs the dependencies, fetches the body assets if the build would not find them, builds humanfit (Release) and
# runs the whole test suite, then the quick unit tests again under AddressSanitizer and UBSan (scripts/sanitize.sh, in
# BUILD_DIR-sanitize).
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
# Every library folder's unit tests again under ASan and UBSan (clang at -O0: about 5 minutes
# to build on 2 cores, 2 to run). Left out there, as not quick at -O0 (40 to 95 s each) and
# run above in Release: two brute-force comparisons and the sliced eigensolver's check.
bash scripts/sanitize.sh "$build_dir-sanitize" -L unit \
  -E '^(MeshClosestPoint\.MatchesBruteForceOnANoisySphere|LaplacianEigenpairs\.SpectrumSlicesGiveTheSamePairsAsOneRun|NormalEstimationTest\.LmsKeepsPointsNearCubeEdgesOnTheirOwnSide)$'
