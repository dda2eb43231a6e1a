#!/usr/bin/env bash
# Sets everything up and runs the main job on a built-in default: a generated figure, auto-segmented (CGAL SDF),
# refined on the add-on's operator path in background Blender; saves out/segrefine_demo.blend, renders a before/after
# picture (initial boundaries red, refined curves blue) and prints the report. See README.md, "Main job".
#
#   ./scripts/run.sh [--out DIR] [--update-docs] [--clusters K] [--max-steps N] [--scheme SEMI_IMPLICIT|EXPLICIT]
#
# --update-docs writes the picture to docs/img/demo_before_after.png instead of DIR (default out/).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
blender -b --factory-startup -noaudio --python-exit-code 1 --python scripts/demo.py -- --addon build/addon "$@" \
  2>&1 | grep -v -E '^(Fra:|EGL Error|Managed to successfully fallback|$)'
exit "${PIPESTATUS[0]}"
