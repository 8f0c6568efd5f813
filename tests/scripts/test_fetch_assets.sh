#!/usr/bin/env bash
# Tests scripts/fetch-assets.sh without network: the "upstream" is a git repository made
# here with MPFB2's layout (src/mpfb/data/...), reached through a file:// URL, and the
# configure step's search order is checked on a copy of the source tree that has no
# ../shared beside it.
# Usage: test_fetch_assets.sh SOURCE_DIR
set -euo pipefail
source_dir="$(cd "$1" && pwd)"
script="$source_dir/scripts/fetch-assets.sh"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
failures=0

check() { # check DESCRIPTION COMMAND...: the command must succeed
  local description="$1"; shift
  if "$@"; then echo "ok: $description"; else echo "FAILED: $description"; failures=$((failures + 1)); fi
}
fails() { ! "$@"; }
contains() { grep -qF -- "$2" "$1" || { echo "  '$1' lacks '$2':"; sed 's/^/    /' "$1"; return 1; }; }

# Upstream: the pinned commit has the four folders plus others that must not be fetched;
# a later commit changes base.obj, so a fetch of the tip instead would show.
upstream="$work/upstream"
data="$upstream/src/mpfb/data"
mkdir -p "$data"/{3dobjs,mesh_metadata,rigs/standard,rigs/other,targets/armslegs,poses}
echo "v 0 1 0" > "$data/3dobjs/base.obj"
echo '{"Left": [0, 1]}' > "$data/mesh_metadata/basemesh_vertex_groups.json"
echo '{}' > "$data/rigs/standard/rig.game_engine.json"
echo '{}' > "$data/rigs/other/rig.json"
echo "0 0.1 0 0" > "$data/targets/armslegs/l-arm.target"
echo "pose" > "$data/poses/pose.bvh"
git_commit() { git -C "$upstream" -c user.name=test -c user.email=test@example.org commit -q "$@"; }
git -C "$upstream" init -q
git -C "$upstream" add -A
git_commit -m "assets"
pinned="$(git -C "$upstream" rev-parse HEAD)"
echo "v 9 9 9" > "$data/3dobjs/base.obj"
git_commit -am "later change"

run_fetch() { # run_fetch LOG ARGS...: runs the script against the test upstream
  local log="$1"; shift
  HOME="$work/home" XDG_DATA_HOME="" HUMANFIT_ASSETS="" \
    HUMANFIT_ASSETS_REPOSITORY="${repository:-file://$upstream}" HUMANFIT_ASSETS_COMMIT="${commit:-$pinned}" \
    bash "$script" "$@" >"$log" 2>&1
}

# 1. A fetch into a named folder: exactly the four folders, at the pinned commit.
out="$work/assets"
check "fetch succeeds" run_fetch "$work/fetch.log" "$out"
check "base.obj is the pinned commit's" contains "$out/3dobjs/base.obj" "v 0 1 0"
check "rigs/standard fetched" test -f "$out/rigs/standard/rig.game_engine.json"
check "targets fetched" test -f "$out/targets/armslegs/l-arm.target"
check "mesh_metadata fetched" test -f "$out/mesh_metadata/basemesh_vertex_groups.json"
check "other rigs not fetched" test ! -e "$out/rigs/other"
check "poses not fetched" test ! -e "$out/poses"
check "no git metadata left" test ! -e "$out/.git"
check "the HUMANFIT_ASSETS line is printed" contains "$work/fetch.log" "HUMANFIT_ASSETS=$out cmake"
no_staging() { ! ls -a "$work" | grep -q makehuman-fetch; }
check "no staging folder left" no_staging

# 2. A second run keeps the complete fetch.
check "second fetch succeeds" run_fetch "$work/again.log" "$out"
check "second fetch says nothing to fetch" contains "$work/again.log" "nothing to fetch"

# 3. A folder that exists but is not a complete fetch is refused, not overwritten.
mkdir -p "$work/partial/3dobjs"
check "partial folder refused" fails run_fetch "$work/partial.log" "$work/partial"
check "partial folder message" contains "$work/partial.log" "is not a complete fetch"
check "partial folder untouched" test ! -e "$work/partial/3dobjs/base.obj"

# 4. An unreachable host says there is no network; nothing is left behind.
repository="https://humanfit-test.invalid/mpfb2.git"
check "unreachable host fails" fails run_fetch "$work/offline.log" "$work/offline"
unset repository
check "unreachable host message" contains "$work/offline.log" "no network?"
check "unreachable host leaves no folder" test ! -e "$work/offline"
check "unreachable host leaves no staging folder" no_staging

# 5. A commit the repository does not have.
commit=0123456789012345678901234567890123456789
check "unknown commit fails" fails run_fetch "$work/unknown.log" "$work/unknown"
unset commit
check "unknown commit message" contains "$work/unknown.log" "could not fetch commit 0123456789012345678901234567890123456789"
check "unknown commit leaves no folder" test ! -e "$work/unknown"

# 6. Never into the source tree.
check "source tree refused" fails run_fetch "$work/inside.log" "$source_dir/assets"
check "source tree message" contains "$work/inside.log" "inside the source tree"
check "source tree untouched" test ! -e "$source_dir/assets"

# 7. --if-missing: a valid HUMANFIT_ASSETS means nothing to fetch; an invalid one is an error.
check "--if-missing with HUMANFIT_ASSETS" env HUMANFIT_ASSETS="$out" bash "$script" --if-missing "$work/not-made"
check "--if-missing made nothing" test ! -e "$work/not-made"
if_missing_with_wrong_env() { HUMANFIT_ASSETS="$work/nowhere" bash "$script" --if-missing >"$work/wrong-env.log" 2>&1; }
check "--if-missing with a wrong HUMANFIT_ASSETS fails" fails if_missing_with_wrong_env
check "--if-missing wrong HUMANFIT_ASSETS message" contains "$work/wrong-env.log" "has no 3dobjs/base.obj"

# 8. Configure's search order, on a copy of the source tree with no ../shared beside it.
copy="$work/tree/humanfit"
mkdir -p "$copy"
(cd "$source_dir" && git ls-files -co --exclude-standard -z | xargs -0 tar -cf - ) | tar -xf - -C "$copy"
configure() { # configure LOG HOME [ARGS...]
  local log="$1" home="$2"; shift 2
  rm -rf "$work/build"
  env -u HUMANFIT_ASSETS HOME="$home" XDG_DATA_HOME="" cmake -S "$copy" -B "$work/build" \
    -DHUMANFIT_BUILD_TESTS=OFF -DHUMANFIT_BUILD_BENCH=OFF -DHUMANFIT_BUILD_EXAMPLES=OFF "$@" >"$log" 2>&1
}
check "configure without assets fails" fails configure "$work/none.log" "$work/empty-home"
check "configure error names the fetch script" contains "$work/none.log" "bash scripts/fetch-assets.sh"
check "fetch into the default folder" run_fetch "$work/default.log"
check "default folder is the documented one" test -f "$work/home/.local/share/humanfit/makehuman/3dobjs/base.obj"
check "configure finds the fetched folder" configure "$work/found.log" "$work/home"
check "configure names the fetched folder" contains "$work/found.log" "MakeHuman assets: $work/home/.local/share/humanfit/makehuman"
check "the option wins over the fetched folder" configure "$work/option.log" "$work/home" -DHUMANFIT_ASSETS="$out"
check "configure names the option's folder" contains "$work/option.log" "MakeHuman assets: $out"

if [ "$failures" -ne 0 ]; then echo "$failures check(s) failed"; exit 1; fi
echo "all checks passed"
