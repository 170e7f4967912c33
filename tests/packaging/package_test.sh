#!/usr/bin/env bash
# PackageInstallTest: builds the .deb with CPack, unpacks it into a scratch root (as dpkg would install
# it, without touching the machine) and runs the installed programs from there: --version of both, eval
# of the installed bundled model, and an offscreen screenshot of the installed explorer, which must open
# the installed model rather than the source tree's.
set -euo pipefail
build="$1"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT

(cd "$build" && cpack -G DEB -B "$scratch/package" >"$scratch/cpack.log") || { cat "$scratch/cpack.log"; exit 1; }
deb="$(ls "$scratch"/package/*.deb)"
info="$(dpkg-deb --info "$deb")"
for dependency in libtorch libglfw3 libopenblas0-pthread; do
  grep -q "Depends:.*$dependency" <<<"$info" || { echo "Depends lacks $dependency:"; echo "$info"; exit 1; }
done
contents="$(dpkg-deb --contents "$deb")"
for file in usr/bin/n3dmm usr/bin/n3dmm-explorer usr/share/n3dmm/default-face-model.n3dmm \
            usr/share/applications/n3dmm-explorer.desktop usr/share/icons/hicolor/256x256/apps/n3dmm.png; do
  grep -q "\./$file\$" <<<"$contents" || { echo "the package lacks $file"; exit 1; }
done

dpkg-deb -x "$deb" "$scratch/root"
usr="$scratch/root/usr"
"$usr/bin/n3dmm" --version | grep -q '^n3dmm [0-9]'
"$usr/bin/n3dmm-explorer" --version | grep -q '^n3dmm-explorer [0-9]'
"$usr/bin/n3dmm" eval --model "$usr/share/n3dmm/default-face-model.n3dmm" | tee "$scratch/eval.txt"
grep -q '^network ' "$scratch/eval.txt"

cd "$scratch"
N3DMM_CONFIG_DIR="$scratch/config" xvfb-run -a -s "-screen 0 1280x1024x24" \
  "$usr/bin/n3dmm-explorer" --frames 2 --screenshot "$scratch/shot.png" | tee "$scratch/explorer.txt"
grep -q "^model $usr/share/n3dmm/default-face-model.n3dmm\$" "$scratch/explorer.txt"
test -s "$scratch/shot.png"
test ! -e "$scratch/config"  # scripted runs leave the settings alone
echo "PackageInstallTest: $(basename "$deb") installs and runs"
