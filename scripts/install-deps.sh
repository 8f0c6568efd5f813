#!/usr/bin/env bash
# Installs every Debian package humanfit needs to build, test and benchmark,
# toolchain included, so it works on a bare Debian 12 (run as root, or with sudo).
# Safe to run more than once: apt-get skips what is already installed.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake git pkg-config ca-certificates
  # libraries
  libceres-dev libeigen3-dev libopenmesh-dev libnanoflann-dev libspectra-dev
  libcli11-dev nlohmann-json3-dev libzip-dev zlib1g-dev libassimp-dev libpng-dev
  # tests and benchmarks (scripts/sanitize.sh uses GCC's sanitizers, which build-essential brings)
  libgtest-dev libgmock-dev libbenchmark-dev
  # the libFuzzer harnesses of fuzz/ (scripts/fuzz.sh)
  clang-14 libclang-rt-14-dev
  # scripts/smpl_pkl_to_npz.py and its test
  python3 python3-numpy
)

as_root=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null 2>&1 || { echo "install-deps.sh: run as root or install sudo" >&2; exit 1; }
  as_root=(sudo)
fi

export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update
"${as_root[@]}" apt-get install -y --no-install-recommends "${packages[@]}"
