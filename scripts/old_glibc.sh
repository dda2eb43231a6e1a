#!/usr/bin/env bash
# Checks that a release package's module links against an older glibc and libstdc++ than bookworm's: Debian bullseye
# (glibc 2.31, GCC 10's libstdc++), debootstrap minbase and nothing else. Its Python is 3.9, which cannot import a
# 3.11 module, so `ldd -r` does what the loader does for Blender: it resolves every symbol with its version; all
# must resolve but the Python API's, which the interpreter provides.
#
#   scripts/old_glibc.sh ZIP
#
# The chroot is created once in /var/cache/segrefine/bullseye-bare (SEGREFINE_BULLSEYE) and reused. Needs root.
set -euo pipefail
cd "$(dirname "$0")/.."
root=${SEGREFINE_BULLSEYE:-/var/cache/segrefine/bullseye-bare}
zip=$(realpath "$1")
source scripts/chroot_lib.sh
chroot_create bullseye

package=/opt/segrefine
chroot_unpack "$zip" $package
report=$(in_chroot sh -c "ldd -r $package/_segrefine*.so 2>&1")
unresolved=$(grep -E 'not found|undefined symbol' <<<"$report" | grep -vE 'undefined symbol: _?Py' || true)
if [ -n "$unresolved" ]; then
  echo "$unresolved" >&2
  echo "old_glibc.sh: the module does not link on bullseye" >&2
  exit 1
fi
glibc=$(in_chroot ldd --version | sed -n '1s/.* //p')
log "$(basename "$zip"): every symbol but the $(grep -cE 'undefined symbol: _?Py' <<<"$report") of the Python API" \
  "resolves on glibc $glibc"
