#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the command-line pipeline on the default data: generates the
# procedural face dataset (once), summarises it, and builds the template's mesh hierarchy and spirals.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${N3DMM_BUILD_DIR:-$root/build}"
data_dir="${N3DMM_DATA_DIR:-$root/out/default-data}"
bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh"
n3dmm="$build_dir/app/n3dmm"
if [ ! -f "$data_dir/test.npy" ]; then
  "$n3dmm" synth --out "$data_dir"
fi
"$n3dmm" dataset --data "$data_dir"
"$n3dmm" hierarchy --template "$data_dir/template.obj" --factors 4,4,4,4
