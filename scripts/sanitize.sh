#!/usr/bin/env bash
# Builds the test suites with AddressSanitizer and UndefinedBehaviorSanitizer (clang at -O0
# by default, in their own build folder) and runs the quick unit tests under them; any
# sanitizer report fails the run. The tests need no default model, so none is built.
# Usage: bash scripts/sanitize.sh [BUILD_DIR [CTEST_ARGUMENTS...]]
#        default BUILD_DIR: build-sanitize; default CTEST_ARGUMENTS: -L unit (other tests:
#        `bash scripts/sanitize.sh build-sanitize -R PlyRead`)
# HUMANFIT_SANITIZE_FOLDERS (default: core render bodymodel fitting spectral registration)
# names the library folders whose test programs are built; tests of the others do not run.
# HUMANFIT_SANITIZE_CXX (default clang++) and HUMANFIT_SANITIZE_OPTIMIZATION (default -O0)
# choose the compiler and level. Clang at -O0 builds the six folders about three times
# faster than GCC at -O1 and checks more (pointer arithmetic on null, for one); the tests
# then run about five times slower. No -g: it triples the compile time of the Eigen and
# Ceres code (reports still name the functions); add it with CXXFLAGS=-g for line numbers.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${1:-build-sanitize}"
shift || true
ctest_arguments=("$@")
[ ${#ctest_arguments[@]} -gt 0 ] || ctest_arguments=(-L unit)
jobs="$(nproc 2>/dev/null || echo 2)"

# A report stops the program with a non-zero status (UBSan too: no recovery); the leak
# suppressions are third-party libraries' own leaks (scripts/sanitize.supp says which).
export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:check_initialization_order=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$PWD/scripts/sanitize.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
sanitizers="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
compiler="${HUMANFIT_SANITIZE_CXX:-clang++}"
optimization="${HUMANFIT_SANITIZE_OPTIMIZATION:--O0}"
if ! command -v "$compiler" >/dev/null; then
  echo "sanitize.sh: no compiler '$compiler' (bash scripts/install-deps.sh installs clang; HUMANFIT_SANITIZE_CXX=g++ uses GCC)" >&2
  exit 1
fi

# Examples ON only because the CLI tests' configuration needs their targets; only the test
# programs of the library folders are built (the CLI tests are all e2e).
cmake -S . -B "$build_dir" -DCMAKE_CXX_COMPILER="$compiler" -DCMAKE_BUILD_TYPE=Sanitize \
  -DCMAKE_CXX_FLAGS_SANITIZE="$optimization $sanitizers" \
  -DCMAKE_EXE_LINKER_FLAGS_SANITIZE="$sanitizers" -DCMAKE_SHARED_LINKER_FLAGS_SANITIZE="$sanitizers" \
  -DHUMANFIT_BUILD_TESTS=ON -DHUMANFIT_BUILD_EXAMPLES=ON -DHUMANFIT_BUILD_BENCH=OFF \
  -DHUMANFIT_BUILD_DEFAULT_MODEL=OFF >/dev/null
targets=()
for folder in ${HUMANFIT_SANITIZE_FOLDERS:-core render bodymodel fitting spectral registration}; do
  targets+=(--target "humanfit_${folder}_tests")
done
cmake --build "$build_dir" -j "$jobs" "${targets[@]}"
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" "${ctest_arguments[@]}"
