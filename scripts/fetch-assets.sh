#!/usr/bin/env bash
# Fetches the CC0 MakeHuman body assets that the default body model is built from, for a
# machine that has only this repository (no ../shared/assets/makehuman beside it).
#
# Usage: bash scripts/fetch-assets.sh [--if-missing] [DIR]
#   DIR           where to put them (default: ~/.local/share/humanfit/makehuman, or
#                 $XDG_DATA_HOME/humanfit/makehuman); must be outside the source tree.
#   --if-missing  do nothing when the build already finds assets (HUMANFIT_ASSETS, then
#                 ../shared/assets/makehuman, then DIR), so the README's set-up command
#                 fetches only where it has to.
#
# What it fetches: the folders 3dobjs/, mesh_metadata/, rigs/standard/ and targets/ of
# src/mpfb/data/ in the MPFB2 repository (github.com/makehumancommunity/mpfb2, assets under
# CC0 1.0) at one pinned commit, whose hash pins the content. It needs git and internet
# access (a shallow fetch of that commit and only those folders; about 55 MB on disk). The folder appears complete or
# not at all: the fetch goes into a temporary folder beside DIR that is renamed at the end.
#
# The build then finds DIR by itself when DIR is the default; otherwise the script prints
# the HUMANFIT_ASSETS line to configure with.
#
# For tests and mirrors: HUMANFIT_ASSETS_REPOSITORY and HUMANFIT_ASSETS_COMMIT override the
# repository URL and the commit.
set -euo pipefail

repository="${HUMANFIT_ASSETS_REPOSITORY:-https://github.com/makehumancommunity/mpfb2.git}"
commit="${HUMANFIT_ASSETS_COMMIT:-80919fa4682335c41847f761a4d79dcad4124732}"
data_path="src/mpfb/data"
folders=(3dobjs mesh_metadata rigs/standard targets)
marker=".humanfit-assets-commit"

source_dir="$(cd "$(dirname "$0")/.." && pwd)"
default_dir="${XDG_DATA_HOME:-$HOME/.local/share}/humanfit/makehuman"

fail() { echo "fetch-assets.sh: $*" >&2; exit 1; }

usage() {
  sed -n '2,/^set -euo/p' "$0" | sed -e '$d' -e 's/^# \{0,1\}//'
}

if_missing=0
target=""
while [ $# -gt 0 ]; do
  case "$1" in
    --if-missing) if_missing=1 ;;
    -h|--help) usage; exit 0 ;;
    -*) fail "unknown option '$1' (see --help)" ;;
    *) [ -z "$target" ] || fail "more than one folder given ('$target' and '$1')"; target="$1" ;;
  esac
  shift
done
target="${target:-$default_dir}"

has_assets() { [ -f "$1/3dobjs/base.obj" ]; }

if [ "$if_missing" -eq 1 ]; then
  if [ -n "${HUMANFIT_ASSETS:-}" ]; then
    has_assets "$HUMANFIT_ASSETS" || fail "HUMANFIT_ASSETS is '$HUMANFIT_ASSETS', which has no 3dobjs/base.obj; unset it to fetch the assets"
    echo "fetch-assets.sh: using HUMANFIT_ASSETS=$HUMANFIT_ASSETS; nothing to fetch"
    exit 0
  fi
  if has_assets "$source_dir/../shared/assets/makehuman"; then
    echo "fetch-assets.sh: assets found at $(cd "$source_dir/../shared/assets/makehuman" && pwd); nothing to fetch"
    exit 0
  fi
fi

# An earlier complete fetch of the same commit is kept as it is.
if [ -f "$target/$marker" ] && [ "$(cat "$target/$marker")" = "$commit" ] && has_assets "$target"; then
  echo "fetch-assets.sh: $target already holds the assets of $commit; nothing to fetch"
else
  [ -e "$target" ] && fail "'$target' exists but is not a complete fetch of commit $commit; remove it or name another folder"
  command -v git >/dev/null 2>&1 || fail "git is needed (bash scripts/install-deps.sh installs it)"

  case "$(realpath -m "$target")/" in
    "$source_dir"/*) fail "'$target' is inside the source tree; the assets must stay outside the repository" ;;
  esac
  parent="$(dirname "$target")"
  mkdir -p "$parent" || fail "cannot create '$parent'"

  staging="$(mktemp -d "$parent/.makehuman-fetch.XXXXXX")"
  trap 'rm -rf "$staging"' EXIT
  clone="$staging/clone"
  log="$staging/git.log"
  git init -q "$clone"
  git -C "$clone" remote add origin "$repository"
  git -C "$clone" config core.sparseCheckout true
  for folder in "${folders[@]}"; do echo "/$data_path/$folder/"; done > "$clone/.git/info/sparse-checkout"

  echo "fetch-assets.sh: fetching MakeHuman assets (CC0) from $repository at $commit ..."
  if ! git -C "$clone" fetch -q --depth 1 --filter=blob:none origin "$commit" >"$log" 2>&1; then
    if grep -qiE 'could not resolve|unable to access|connection (refused|timed out)|network is unreachable|failed to connect' "$log"; then
      fail "cannot reach $repository (no network?). Fetch on a machine with internet access and copy the folder, or point HUMANFIT_ASSETS at a copy of MPFB2's src/mpfb/data. git said: $(tail -n 1 "$log")"
    fi
    fail "git could not fetch commit $commit from $repository: $(tail -n 3 "$log" | tr '\n' ' ')"
  fi
  git -C "$clone" -c advice.detachedHead=false checkout -q FETCH_HEAD >"$log" 2>&1 \
    || fail "git could not check out the assets of $commit: $(tail -n 3 "$log" | tr '\n' ' ')"

  assembled="$staging/makehuman"
  for folder in "${folders[@]}"; do
    [ -d "$clone/$data_path/$folder" ] || fail "commit $commit of $repository has no $data_path/$folder/"
    mkdir -p "$assembled/$(dirname "$folder")"
    mv "$clone/$data_path/$folder" "$assembled/$folder"
  done
  has_assets "$assembled" || fail "commit $commit of $repository has no $data_path/3dobjs/base.obj"
  echo "$commit" > "$assembled/$marker"
  mv "$assembled" "$target"
  echo "fetch-assets.sh: assets written to $target"
fi

target_abs="$(realpath "$target")"
if [ "$target_abs" = "$(realpath -m "$default_dir")" ]; then
  echo "fetch-assets.sh: the build finds them there by itself (or configure with HUMANFIT_ASSETS=$target_abs)"
else
  echo "fetch-assets.sh: configure with: HUMANFIT_ASSETS=$target_abs cmake -S . -B build"
fi
