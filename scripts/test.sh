#!/usr/bin/env bash
# Sets everything up and runs all test tiers: GoogleTest, pytest on the module, pytest inside Blender 3.4.1 (and its
# real UI under Xvfb), then the Blender tier again in Blender 4.3.2 in a Debian trixie chroot (Python 3.13, CGAL 6).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
ctest --test-dir build --output-on-failure -j2
scripts/trixie.sh
# Packages: the 3.4 zip and the 4.3 extension, each installed into its Blender and its operator run once.
scripts/package.sh
