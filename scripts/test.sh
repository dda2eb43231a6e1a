#!/usr/bin/env bash
# Sets everything up and runs all test tiers: lint (pyflakes, clang-format, sizes), GoogleTest, pytest on the module,
# pytest inside Blender 3.4.1 (and its real UI under Xvfb), the sanitizer tier (ASan + UBSan) and the fuzz tier
# (libFuzzer), then the Blender tier again in Blender 4.3.2 in a Debian trixie chroot (Python 3.13, CGAL 6).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
# Lint tier: pyflakes over the Python sources (scripts/lint.py: Blender's property annotations, # noqa), the C++
# sources against .clang-format, and the size limits of files and functions (scripts/check_structure.py).
/usr/bin/python3 scripts/lint.py addon tests bench scripts python
git ls-files -z '*.cpp' '*.h' | xargs -0 clang-format-14 --style=file --dry-run --Werror
/usr/bin/python3 scripts/check_structure.py
scripts/build.sh
ctest --test-dir build --output-on-failure -j2
# Sanitizer tier: the GoogleTest binary, the CLI and the Python module built with ASan + UBSan in build-asan; the
# GoogleTest suite, then the Python tier (module and CLI cases, the bad-input suite among them) on the sanitized
# module, which needs the sanitizer runtimes preloaded into Python. The batch tests are left out: their Dask worker
# processes would each start under the sanitizers, and they exercise the same refine() calls.
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSEGREFINE_SANITIZE=ON \
  -DPython_EXECUTABLE=/usr/bin/python3 >/dev/null
ninja -C build-asan -j2 segrefine_tests segrefine addon_stage
# -R '\.': GoogleTest's Suite.Test names only.
UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir build-asan --output-on-failure -j2 -R '\.'
# detect_leaks=0: CPython keeps its interned objects to exit, which LeakSanitizer reports as leaks.
LD_PRELOAD="$(gcc -print-file-name=libasan.so) $(gcc -print-file-name=libubsan.so)" ASAN_OPTIONS=detect_leaks=0 \
  UBSAN_OPTIONS=print_stacktrace=1 SEGREFINE_BUILD=build-asan PYTHONPATH=build-asan:build-asan/addon \
  /usr/bin/python3 -m pytest -q -p no:cacheprovider tests/python \
  --ignore=tests/python/test_batch.py --ignore=tests/python/test_batch_cluster.py
# Fuzz tier: the libFuzzer targets (mesh readers, refine on small meshes) built with clang in build-fuzz, 60 s each.
tests/fuzz/run.sh 60
scripts/trixie.sh
# Packages: the 3.4 zip and the 4.3 extension, each installed into its Blender and its operator run once; the
# extension for the official 4.2-5.0 builds, validated and run in a bare bookworm chroot (scripts/release.sh).
scripts/package.sh
