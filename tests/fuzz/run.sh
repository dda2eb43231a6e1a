#!/usr/bin/env bash
# The fuzz tier: builds the libFuzzer targets with clang in build-fuzz and runs each from its seed corpus
# (tests/fuzz/corpus/<target>) for a bounded time. New inputs go to a scratch corpus, not into the repository; a
# crash leaves its input in build-fuzz/artifacts/ and fails the run.
#   tests/fuzz/run.sh [SECONDS [EXTRA LIBFUZZER FLAGS...]]   (default 60 s per target)
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-60}
shift || true
cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DSEGREFINE_FUZZ=ON -DSEGREFINE_TESTS=OFF -DPython_EXECUTABLE=/usr/bin/python3 >/dev/null
ninja -C build-fuzz -j2 fuzz_mesh_readers fuzz_refine
mkdir -p build-fuzz/artifacts
export UBSAN_OPTIONS=print_stacktrace=1
for target in mesh_readers refine; do
  scratch=build-fuzz/corpus/$target
  mkdir -p "$scratch"
  echo "fuzz: $target for ${seconds} s"
  build-fuzz/tests/fuzz/fuzz_$target -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix=build-fuzz/artifacts/$target- "$@" "$scratch" tests/fuzz/corpus/$target
done
