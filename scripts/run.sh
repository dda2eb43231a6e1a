#!/usr/bin/env bash
# Sets everything up and runs the main job on a built-in default.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
/usr/bin/python3 bench/operator_accuracy.py --out docs/img
