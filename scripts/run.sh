#!/usr/bin/env bash
# Installs the dependencies, builds, and opens the explorer window on the bundled default model. Extra
# arguments go to the explorer (for example a model file, or --dataset DIR).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${N3DMM_BUILD_DIR:-$root/build}"
bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh"
if [ -z "${DISPLAY:-}" ] && [ -z "${WAYLAND_DISPLAY:-}" ]; then
  echo "run.sh: no display (DISPLAY is not set). The explorer needs a desktop session; on a server try" >&2
  echo "  xvfb-run -a $build_dir/app/n3dmm-explorer --screenshot explorer.png" >&2
  exit 1
fi
exec "$build_dir/app/n3dmm-explorer" "$@"
