#!/usr/bin/env bash
# Sets everything up and runs all test tiers: GoogleTest, pytest on the module, pytest inside Blender.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
ctest --test-dir build --output-on-failure -j2
