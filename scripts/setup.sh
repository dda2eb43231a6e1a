#!/usr/bin/env bash
# Installs every Debian package segrefine needs (idempotent; skips apt when all are present).
set -euo pipefail
packages=(
  blender pybind11-dev libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev
  python3-numpy python3-scipy python3-pytest python3-matplotlib python3-dask python3-distributed python3-tqdm
  libgtest-dev libgmock-dev libbenchmark-dev cmake ninja-build g++ xvfb xauth debootstrap libgl1-mesa-dri zip unzip
  clang-14 libclang-rt-14-dev libfuzzer-14-dev
  libcli11-dev nlohmann-json3-dev pyflakes3 clang-format-14
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update
  # With recommends: Blender renders headless through Mesa, which comes in as a recommendation.
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y "${missing[@]}"
else
  echo "setup: all Debian packages present"
fi
