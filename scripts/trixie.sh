#!/usr/bin/env bash
# Builds segrefine in a Debian trixie chroot (Blender 4.3.2, Python 3.13, CGAL 6, pybind11 2.13) and runs the
# Blender test tier there. The chroot is created once and reused; it lives outside the clone.
#
#   scripts/trixie.sh                 create/reuse the chroot, build, run the Blender tests (ctest -R blender)
#   scripts/trixie.sh --setup-only    only create/update the chroot
#   scripts/trixie.sh -- CMD ...      run CMD inside the chroot, in the copied source tree (e.g. scripts/package.sh)
#
# Environment: SEGREFINE_TRIXIE (chroot dir, default /var/cache/segrefine/trixie), SEGREFINE_TRIXIE_TESTS (ctest -R
# regex, default "blender"). Needs root (debootstrap, chroot, mount).
set -euo pipefail
cd "$(dirname "$0")/.."
source_dir=$PWD
root=${SEGREFINE_TRIXIE:-/var/cache/segrefine/trixie}
test_regex=${SEGREFINE_TRIXIE_TESTS:-blender}
packages=(
  blender g++ cmake ninja-build pybind11-dev libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev
  python3-numpy python3-scipy python3-pytest libgtest-dev libgmock-dev xvfb xauth ca-certificates
  libcli11-dev nlohmann-json3-dev
)
source scripts/chroot_lib.sh
chroot_create trixie
chroot_bind_system
chroot_install "${packages[@]}"
[ "${1:-}" = "--setup-only" ] && { log "chroot ready"; exit 0; }

# Copy the working tree (tracked and untracked, not ignored: no host build dirs) into the chroot.
log "copying the source into $root/src/segrefine"
mkdir -p "$root/src/segrefine"
# Mirror it: drop what an earlier copy left (renamed or deleted files), keep the build dir for incremental builds.
find "$root/src/segrefine" -mindepth 1 -maxdepth 1 ! -name build ! -name dist -exec rm -rf {} +
git ls-files -z -co --exclude-standard | tar -C "$source_dir" --null -T - -cf - | tar -C "$root/src/segrefine" -xf -

in_chroot bash -c 'blender -b --factory-startup -noaudio --python-expr "import sys; print(\"trixie: Python\", sys.version.split()[0])" 2>/dev/null | grep -E "^(Blender|trixie)"' || true
if [ "${1:-}" = "--" ]; then
  shift
  in_chroot bash -c 'cd /src/segrefine && "$@"' bash "$@"
  exit
fi

log "building (Python 3.13, CGAL 6) in /src/segrefine/build"
in_chroot env SEGREFINE_JOBS="${SEGREFINE_JOBS:-2}" bash -c 'cd /src/segrefine \
  && cmake -S . -B build -G Ninja -DPython_EXECUTABLE=/usr/bin/python3 >/dev/null \
  && ninja -C build -j"$SEGREFINE_JOBS" addon_stage'
log "running ctest -R $test_regex"
status=0
in_chroot bash -c "cd /src/segrefine && ctest --test-dir build --output-on-failure -R '$test_regex'" || status=$?
log "done (exit $status)"
exit $status
