#!/usr/bin/env bash
# Checks a release package in a bare Debian bookworm, as on a user's machine: debootstrap minbase plus python3 and
# python3-numpy, no development packages (no GMP headers or archives, no compiler).
#
#   scripts/bare_bookworm.sh ZIP    unpack ZIP, check that ldd finds every library the module needs (the ones the
#                                   package bundles from the package), import the module and refine a sphere with it
#                                   (tests/release/bare_refine.py)
#
# The chroot is created once in /var/cache/segrefine/bookworm-bare (SEGREFINE_BARE_BOOKWORM) and reused. Needs root.
set -euo pipefail
cd "$(dirname "$0")/.."
root=${SEGREFINE_BARE_BOOKWORM:-/var/cache/segrefine/bookworm-bare}
zip=$(realpath "$1")
source scripts/chroot_lib.sh
chroot_create bookworm
chroot_bind_system
chroot_install python3 python3-numpy
dev=$(in_chroot dpkg-query -W -f '${Package}\n' | grep -E -- '-dev$' || true)
[ -z "$dev" ] || { echo "bare_bookworm.sh: development packages in $root: $dev" >&2; exit 1; }

package=/opt/segrefine
chroot_unpack "$zip" $package
cp tests/release/bare_refine.py "$root/opt/"
libraries=$(in_chroot sh -c "ldd $package/_segrefine*.so")
echo "$libraries"
if grep -q 'not found' <<<"$libraries"; then
  echo "bare_bookworm.sh: the module needs a library this system lacks" >&2
  exit 1
fi
for bundled in "$root$package"/*.so.*; do
  name=$(basename "$bundled")
  grep -q "$name => $package/$name " <<<"$libraries" \
    || { echo "bare_bookworm.sh: $name is not loaded from the package" >&2; exit 1; }
done
in_chroot python3 /opt/bare_refine.py "$package"
log "$(basename "$zip"): imports and refines in bare bookworm"
