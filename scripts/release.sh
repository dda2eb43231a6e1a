#!/usr/bin/env bash
# Builds the extension for the official Blender builds 4.2 to 5.0 (Linux x64, their bundled Python 3.11) into dist/:
#   segrefine-VERSION-blender4.2-py311-linux-x64.zip
# The module is built here for /usr/bin/python3 (3.11) in build-release with SEGREFINE_PORTABLE (docs/design.md,
# "The release module"); this script checks what that promises (glibc symbol versions within Blender 4.2's 2.28, no
# libstdc++ dependency), bundles the libraries outside glibc and the GCC runtime (libgmp.so.10) next to the module,
# sets blender_version_max to 5.1.0 (the builds with Python 3.11 end at 5.0), has the trixie chroot's Blender 4.3.2
# validate the package (`blender --command extension validate`; it cannot load a 3.11 module), runs the module in a
# bare bookworm chroot (scripts/bare_bookworm.sh) and links it on bullseye's older glibc (scripts/old_glibc.sh).
# Needs root for the chroots.
# Environment: SEGREFINE_RELEASE_BUILD_DIR (default build-release), SEGREFINE_JOBS (ninja -j, default 2),
# SEGREFINE_TRIXIE (as in scripts/trixie.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/stage_package.sh
version=$(sed -n 's/^version = "\(.*\)"/\1/p' blender_manifest.toml)
build=${SEGREFINE_RELEASE_BUILD_DIR:-build-release}
fail() { echo "release.sh: $*" >&2; exit 1; }

cmake -S . -B "$build" -G Ninja -DPython_EXECUTABLE=/usr/bin/python3 -DSEGREFINE_PORTABLE=ON -DSEGREFINE_TESTS=OFF \
  >/dev/null
ninja -C "$build" -j"${SEGREFINE_JOBS:-2}" addon_stage >/dev/null
stage=$(mktemp -d)
py=$(stage_package "$build" "$stage")
[ "$py" = 3.11 ] || fail "the module is built for Python $py; the official Blender 4.2 to 5.0 run 3.11"
module=$(echo "$stage"/_segrefine*.so)

symbols=$(objdump -T "$module")
glibc=$(grep -o 'GLIBC_[0-9.]*' <<<"$symbols" | sed 's/GLIBC_//' | sort -uV | tail -1)
[ "$(printf '%s\n' "$glibc" 2.28 | sort -V | tail -1)" = 2.28 ] || fail "the module needs glibc $glibc (> 2.28)"
! grep -qE 'GLIBCXX_|CXXABI_' <<<"$symbols" || fail "the module needs the system's libstdc++"
ldd "$module" | awk '$2 == "=>" {print $1, $3}' | while read -r name path; do
  case $name in
    libc.so.* | libm.so.* | libpthread.so.* | libdl.so.* | librt.so.* | libgcc_s.so.*) ;;
    *) cp -L "$path" "$stage/$name" ;;
  esac
done
sed -i 's/^blender_version_min = .*/&\nblender_version_max = "5.1.0"/' "$stage/blender_manifest.toml"

mkdir -p dist
name=segrefine-$version-blender4.2-py311-linux-x64.zip
rm -f "dist/$name"
(cd "$stage" && zip -qr - .) >"dist/$name"
rm -rf "$stage"
echo "release.sh: dist/$name ($(du -k "dist/$name" | cut -f1) KiB; glibc up to $glibc; bundled:" \
  "$(unzip -Z1 "dist/$name" | grep '\.so\.' | paste -sd ' '))"

root=${SEGREFINE_TRIXIE:-/var/cache/segrefine/trixie}
scripts/trixie.sh --setup-only >/dev/null
cp "dist/$name" "$root/tmp/"
scripts/trixie.sh -- blender --command extension validate "/tmp/$name"
rm -f "$root/tmp/$name"
scripts/bare_bookworm.sh "dist/$name"
scripts/old_glibc.sh "dist/$name"
