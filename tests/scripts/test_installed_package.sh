#!/usr/bin/env bash
# Tests humanfit as a user installs it: `cmake --install` into a temporary prefix, which is
# then moved (an installed humanfit must not depend on where it was installed, nor on the
# build tree); the installed CLI finds the installed default model by itself; the examples
# are built as a project of their own against the package (examples/standalone,
# find_package(humanfit REQUIRED)) and run on the installed model, the README's library
# program (examples/fit_scan_file.cpp) among them.
# Usage: test_installed_package.sh BUILD_DIR SOURCE_DIR [CMAKE]
# Exits 77 (skipped) when the build has no default model to install.
set -euo pipefail
build_dir="$(cd "$1" && pwd)"
source_dir="$(cd "$2" && pwd)"
cmake="${3:-cmake}"
# Physical path: the installed CLI names its model by its own resolved location.
work="$(cd "$(mktemp -d "${TMPDIR:-/tmp}/humanfit-package.XXXXXX")" && pwd -P)"

# `cmake --install` writes BUILD_DIR/install_manifest.txt: keep the user's (it lists what
# their own install put where), and leave none where there was none.
manifest="$build_dir/install_manifest.txt"
if [ -e "$manifest" ]; then cp -p "$manifest" "$work/user_install_manifest.txt"; fi
restore() {
  if [ -e "$work/user_install_manifest.txt" ]; then cp -p "$work/user_install_manifest.txt" "$manifest"; else rm -f "$manifest"; fi
  rm -rf "$work"
}
trap restore EXIT

fail() { echo "FAILED: $*" >&2; exit 1; }
# number_after TEXT PATTERN: the number that follows PATTERN in TEXT (first match).
number_after() { grep -oE "$2 *[0-9.eE+-]+" <<<"$1" | head -n 1 | grep -oE '[0-9.eE+-]+$' || true; }
# below VALUE BOUND: VALUE is a number under BOUND.
below() { awk -v value="$1" -v bound="$2" 'BEGIN { exit !(value != "" && value + 0 == value && value < bound) }'; }

"$cmake" --install "$build_dir" --prefix "$work/installed" > "$work/install.log" \
  || { cat "$work/install.log"; fail "cmake --install"; }
if [ ! -f "$work/installed/share/humanfit/humanfit-default.npz" ]; then
  echo "skipped: the build has no default model ($build_dir/models/humanfit-default.npz) to install"
  exit 77
fi
prefix="$work/prefix"
mv "$work/installed" "$prefix"
config="$(find "$prefix" -name humanfitConfig.cmake)"
[ -n "$config" ] || fail "no humanfitConfig.cmake under the prefix"
for file in bin/humanfit include/humanfit/humanfit.h include/humanfit/version.h \
            include/humanfit/bodymodel/internal/forward_kernels.h share/humanfit/humanfit-default.report.json; do
  [ -e "$prefix/$file" ] || fail "not installed: $file"
done
for library in core render bodymodel spectral fitting registration; do
  [ -n "$(find "$prefix" -name "libhumanfit_$library.*")" ] || fail "not installed: libhumanfit_$library"
done
echo "ok: installed and moved to $prefix"

# The installed CLI: the package's version, and the model beside it, not the build tree's.
version="$(sed -n 's/^set(PACKAGE_VERSION "\(.*\)")$/\1/p' "$(dirname "$config")/humanfitConfigVersion.cmake")"
[ -n "$version" ] || fail "no PACKAGE_VERSION in humanfitConfigVersion.cmake"
cli_version="$(env -u HUMANFIT_MODEL "$prefix/bin/humanfit" --version)"
[ "$cli_version" = "humanfit $version" ] || fail "humanfit --version says '$cli_version', the package is $version"
info="$(env -u HUMANFIT_MODEL "$prefix/bin/humanfit" model info)" || fail "installed humanfit model info: $info"
model="$prefix/share/humanfit/humanfit-default.npz"
grep -qxF "model: $model" <<<"$info" || fail "installed humanfit does not use the installed model: $(head -n 1 <<<"$info")"
vertices="$(sed -n 's/^vertices: //p' <<<"$info")"
echo "ok: humanfit --version is $version; model info reads $model ($vertices vertices)"

# The examples as an outside project.
"$cmake" -S "$source_dir/examples/standalone" -B "$work/examples" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$work/configure.log" 2>&1 || { cat "$work/configure.log"; fail "configuring examples/standalone"; }
grep -qF "humanfit $version, default model: $model" "$work/configure.log" \
  || { cat "$work/configure.log"; fail "find_package(humanfit) did not give the version and model of the installed package"; }
grep -qxF "humanfit_DIR:PATH=$(dirname "$config")" "$work/examples/CMakeCache.txt" || fail "humanfit was not found in the prefix"
"$cmake" --build "$work/examples" -j 2 > "$work/build.log" 2>&1 || { cat "$work/build.log"; fail "building examples/standalone"; }
echo "ok: examples/standalone configured and built against the package"

# Run on the installed model (programs outside the prefix are told where it is).
export HUMANFIT_MODEL="$model"
cd "$work"
output="$("$work/examples/pose_body" "$work/posed.ply")" || fail "pose_body: $output"
grep -qF "wrote $work/posed.ply: $vertices vertices" <<<"$output" || fail "pose_body: $output"
grep -qaxF "element vertex $vertices" "$work/posed.ply" || fail "posed.ply does not have the model's $vertices vertices"
echo "ok: pose_body: $output"

output="$("$work/examples/fit_scan" "" "$work/fit_scan.ply")" || fail "fit_scan: $output"
error="$(number_after "$output" "mean vertex error:")"
below "$error" 6 || fail "fit_scan's mean vertex error is '$error' mm, not under 6 mm: $output"
echo "ok: fit_scan: mean vertex error $error mm"

output="$("$work/examples/register_scan" --simulate "$work/registered")" || fail "register_scan: $output"
error="$(number_after "$output" "mm, registered")"
below "$error" 3 || fail "register_scan's registered error is '$error' mm, not under 3 mm: $output"
grep -qF '"status": "ok"' "$work/registered/report.json" || fail "register_scan's report.json has no status ok"
echo "ok: register_scan --simulate: registered $error mm from the truth, status ok"

# The README's program, on a scan the installed CLI simulates (no noise: the fit should
# reach the surface within a few millimetres).
"$prefix/bin/humanfit" simulate --random-pose 2 --points 3000 --noise-mm 0 -o "$work/scan.ply" > /dev/null \
  || fail "installed humanfit simulate"
output="$("$work/examples/fit_scan_file" "$work/scan.ply" "$work/fitted.ply")" || fail "fit_scan_file: $output"
distance="$(number_after "$output" "scan-to-fit distance: mean")"
below "$distance" 5 || fail "fit_scan_file's mean scan-to-fit distance is '$distance' mm, not under 5 mm: $output"
grep -qaxF "element vertex $vertices" "$work/fitted.ply" || fail "fitted.ply does not have the model's $vertices vertices"
echo "ok: fit_scan_file: mean scan-to-fit distance $distance mm"

echo "installed package: all checks passed"
