#!/usr/bin/env bash
# Configures and builds n3dmm in build/ (Release, warnings as errors). Usage: scripts/build.sh [extra cmake args]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${N3DMM_BUILD_DIR:-$root/build}"
cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DN3DMM_WERROR=ON -DN3DMM_BUILD_GUI=ON "$@"
cmake --build "$build_dir" -j "$(nproc)"
