#!/usr/bin/env bash
# Builds the installable packages into dist/:
#   segrefine-VERSION-blender3.4-pyXY-linux-x64.zip   legacy add-on (bl_info) for Debian bookworm's Blender 3.4,
#                                                      module built here for /usr/bin/python3 (3.11)
#   segrefine-VERSION-blender4.3-pyXY-linux-x64.zip   extension (blender_manifest.toml) built with
#                                                      `blender --command extension build` in the trixie chroot
#                                                      (Blender 4.3.2, Python 3.13), checked with `extension
#                                                      validate`, installed there and run once.
#   segrefine-VERSION-blender4.2-py311-linux-x64.zip  extension for the official Blender 4.2 to 5.0 builds (their
#                                                      Python 3.11), module built here in build-release: made and
#                                                      checked by scripts/release.sh
# The compiled module works with one Python minor version only: the file name says which (pyXY), and so does
# python_version.txt inside; the add-on names both versions when they do not match.
#
#   scripts/package.sh              all three (the extensions need root for the chroots; see scripts/trixie.sh)
#   scripts/package.sh --legacy     only the 3.4 zip
# Environment: SEGREFINE_BUILD_DIR (host build dir, default build), SEGREFINE_JOBS (ninja -j, default 2).
#   scripts/package.sh --extension-here BUILD_DIR OUT_DIR   (used inside the chroot) build+validate+install+run
set -euo pipefail
cd "$(dirname "$0")/.."
version=$(sed -n 's/^version = "\(.*\)"/\1/p' blender_manifest.toml)

source scripts/stage_package.sh

if [ "${1:-}" = "--extension-here" ]; then
  build=$2 out=$3
  cmake -S . -B "$build" -G Ninja -DPython_EXECUTABLE=/usr/bin/python3 >/dev/null
  ninja -C "$build" -j"${SEGREFINE_JOBS:-2}" addon_stage >/dev/null
  stage=$(mktemp -d)/segrefine
  py=$(stage_package "$build" "$stage")
  blender_version=$(blender -b --factory-startup -noaudio --python-expr "import bpy; print('V', bpy.app.version_string)" \
    2>/dev/null | sed -n 's/^V \([0-9]*\.[0-9]*\).*/\1/p')
  mkdir -p "$out"
  zip_path="$out/segrefine-$version-blender$blender_version-py${py/./}-linux-x64.zip"
  rm -f "$zip_path"
  blender --command extension build --source-dir "$stage" --output-filepath "$zip_path"
  blender --command extension validate "$zip_path"
  # Install into a throw-away user profile and run the operator from the installed extension.
  export BLENDER_USER_RESOURCES
  BLENDER_USER_RESOURCES=$(mktemp -d)
  blender --command extension install-file -r user_default -e "$zip_path"
  output=$(blender -b --factory-startup -noaudio --python-exit-code 1 --python tests/blender/extension_smoke.py 2>&1) \
    || { echo "$output" | tail -20 >&2; echo "package.sh: the extension did not run" >&2; exit 1; }
  echo "$output" | grep -E "^extension_smoke"
  rm -rf "$BLENDER_USER_RESOURCES"
  echo "package.sh: $zip_path (extension, Python $py, Blender $blender_version)"
  exit 0
fi

mkdir -p dist
build=${SEGREFINE_BUILD_DIR:-build}
cmake -S . -B "$build" -G Ninja -DPython_EXECUTABLE=/usr/bin/python3 >/dev/null
ninja -C "$build" -j"${SEGREFINE_JOBS:-2}" addon_stage >/dev/null
stage=$(mktemp -d)
py=$(stage_package "$build" "$stage/segrefine")
legacy="dist/segrefine-$version-blender3.4-py${py/./}-linux-x64.zip"
rm -f "$legacy"
(cd "$stage" && zip -qr - segrefine) >"$legacy"
rm -rf "$stage"
# Install it into a throw-away user profile of this machine's Blender 3.4 and run the operator from it.
profile=$(mktemp -d)
output=$(BLENDER_USER_SCRIPTS=$profile BLENDER_USER_CONFIG=$profile/config blender -b --factory-startup -noaudio \
  --python-exit-code 1 --python tests/blender/extension_smoke.py -- --legacy "$PWD/$legacy" 2>&1) \
  || { echo "$output" | tail -20 >&2; echo "package.sh: the legacy package did not run" >&2; exit 1; }
echo "$output" | grep -E "^extension_smoke"
rm -rf "$profile"
echo "package.sh: $legacy (legacy add-on, Python $py, Blender 3.4)"
[ "${1:-}" = "--legacy" ] && exit 0

root=${SEGREFINE_TRIXIE:-/var/cache/segrefine/trixie}
scripts/trixie.sh -- scripts/package.sh --extension-here build /src/segrefine/dist
cp "$root"/src/segrefine/dist/segrefine-"$version"-blender4*.zip dist/
scripts/release.sh
ls -l dist/
