#!/usr/bin/env bash
# Builds the libFuzzer harnesses of fuzz/ with clang (AddressSanitizer and UBSan on humanfit's
# code) and runs one for SECONDS seconds. Needs clang-14 and libclang-rt-14-dev (Debian;
# scripts/install-deps.sh installs them); CI does not run it.
# Usage: bash scripts/fuzz.sh TARGET SECONDS [BUILD_DIR]   (TARGET: fuzz_<name> for a folder
#        fuzz/seeds/<name>/, one per reader: fuzz_ply, fuzz_npz, fuzz_bvh, ...; default
#        BUILD_DIR: build-fuzz)
# The corpus starts from fuzz/seeds/<format>/ and grows in BUILD_DIR/corpus/TARGET/; an input
# that crashes is written to BUILD_DIR/crashes/TARGET/ and the script exits non-zero.
set -euo pipefail
cd "$(dirname "$0")/.."
targets() { for seeds in fuzz/seeds/*/; do seeds="${seeds%/}"; printf ' fuzz_%s' "${seeds##*/}"; done; }
if [ $# -lt 2 ]; then
  echo "usage: bash scripts/fuzz.sh TARGET SECONDS [BUILD_DIR]   (TARGET: one of$(targets))" >&2
  exit 2
fi
target="$1"
seconds="$2"
build_dir="${3:-build-fuzz}"
if [ ! -d "fuzz/seeds/${target#fuzz_}" ] || [ "${target#fuzz_}" = "$target" ]; then
  echo "fuzz.sh: unknown target '$target' (one of$(targets))" >&2
  exit 2
fi
command -v clang++-14 >/dev/null 2>&1 || { echo "fuzz.sh: clang++-14 not found (apt-get install clang-14 libclang-rt-14-dev)" >&2; exit 1; }

cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 \
  -DHUMANFIT_BUILD_FUZZERS=ON -DHUMANFIT_BUILD_TESTS=OFF -DHUMANFIT_BUILD_BENCH=OFF \
  -DHUMANFIT_BUILD_EXAMPLES=OFF -DHUMANFIT_BUILD_DEFAULT_MODEL=OFF >/dev/null
cmake --build "$build_dir" -j "$(nproc 2>/dev/null || echo 2)" --target "$target"

corpus="$build_dir/corpus/$target"
crashes="$build_dir/crashes/$target"
mkdir -p "$corpus" "$crashes"
# No leak checks: Assimp 5.2 leaks on some malformed files (an ascii STL with a bad number),
# which is not humanfit's to fix.
ASAN_OPTIONS="detect_leaks=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}" \
  "$build_dir/fuzz/$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix="$crashes/" "$corpus" "fuzz/seeds/${target#fuzz_}"
