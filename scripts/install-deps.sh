#!/usr/bin/env bash
# Installs every build and test dependency of n3dmm from Debian 12 packages (Python with numpy, scipy and
# torch reads the reference PyTorch code's checkpoints for `n3dmm import-neural3dmm`), then the pinned glTF
# validator the export tests run (npm ci in tools/gltf-validator); universal-ctags measures the functions for
# FunctionLength.NoFunctionGrowsPastEightyLines. Idempotent. With the argument
# `fuzz`, also clang and libFuzzer (scripts/fuzz.sh).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

packages=(
  build-essential cmake ninja-build pkg-config
  libtorch-dev libopenblas0-pthread libgloo-dev libdnnl-dev
  libglfw3-dev libimgui-dev libglm-dev libgl-dev libepoxy-dev
  libopenmesh-dev libtinygltf-dev libstb-dev nlohmann-json3-dev
  googletest libgtest-dev universal-ctags
  xvfb xauth libgl1-mesa-dri
  assimp-testmodels
  nodejs npm
  python3 python3-numpy python3-scipy python3-torch
)
# scripts/fuzz.sh: clang and libFuzzer.
if [ "${1:-}" = fuzz ]; then packages+=(clang-14 libclang-rt-14-dev); fi

missing=()
for package in "${packages[@]}"; do
  # Some nodejs builds bundle npm (and conflict with Debian's npm package): a working npm command counts.
  if [ "$package" = npm ] && command -v npm >/dev/null 2>&1; then continue; fi
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
else
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -q
  "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# The Khronos glTF-Validator, pinned by tools/gltf-validator/package-lock.json. Skipped when node_modules
# was installed from this very lock file.
validator="$root/tools/gltf-validator"
stamp="$validator/node_modules/.n3dmm-package-lock.sha256"
lock_sum="$(sha256sum "$validator/package-lock.json" | cut -d' ' -f1)"
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$lock_sum" ] && [ -f "$validator/node_modules/gltf-validator/package.json" ]; then
  echo "install-deps: glTF validator up to date"
else
  echo "install-deps: npm ci --prefix tools/gltf-validator"
  npm ci --prefix "$validator" --no-audit --no-fund
  echo "$lock_sum" > "$stamp"
fi
