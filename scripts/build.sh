#!/usr/bin/env bash
# Configures and builds segrefine in ./build (Release) for Blender's /usr/bin/python3.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DPython_EXECUTABLE=/usr/bin/python3 >/dev/null
ninja -C build
