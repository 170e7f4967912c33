#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, our code under AddressSanitizer and UndefinedBehaviorSanitizer) in
# build-fuzz/ and runs each from its seed corpus (fuzz/corpus/, plus Debian's assimp test models for the
# mesh readers):
#   bash scripts/fuzz.sh [RUNS]     RUNS executions per target (default 1000000)
#   bash scripts/fuzz.sh SECONDSs   each target for that long instead (e.g. 600s)
# A crash, leak, 10 s hang or sanitizer report stops that target, keeps the input in
# build-fuzz/findings/TARGET/ and makes the script exit non-zero.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
budget="${1:-1000000}"
if [[ "$budget" =~ ^[0-9]+s$ ]]; then
  limit=(-max_total_time="${budget%s}")
elif [[ "$budget" =~ ^[0-9]+$ ]]; then
  limit=(-runs="$budget")
else
  echo "fuzz.sh: expected a number of runs (1000000) or of seconds (600s), got '$budget'" >&2
  exit 2
fi
build="${N3DMM_FUZZ_BUILD_DIR:-$root/build-fuzz}"
bash "$root/scripts/install-deps.sh" fuzz
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 \
  -DN3DMM_FUZZ=ON -DN3DMM_BUILD_GUI=OFF -DN3DMM_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j "${N3DMM_JOBS:-$(nproc)}" --target checkpoint_fuzzer npy_fuzzer mesh_fuzzer

declare -A max_len=([checkpoint]=131072 [npy]=4096 [mesh]=16384)
status=0
for target in checkpoint npy mesh; do
  corpus="$build/corpus/$target"
  findings="$build/findings/$target"
  mkdir -p "$corpus" "$findings"
  cp "$root/fuzz/corpus/$target/"* "$corpus/"
  if [ "$target" = mesh ]; then
    # Real-world files, broken ones included; the first byte picks the reader (0 OBJ, 1 PLY, 2 OFF).
    selector=0
    for extension in obj ply off; do
      for file in /usr/share/assimp/models/"${extension^^}"/*."$extension"; do
        [ -f "$file" ] && [ "$(stat -c %s "$file")" -le "${max_len[mesh]}" ] || continue
        { printf "\\x0$selector"; cat "$file"; } >"$corpus/assimp-$(basename "$file")"
      done
      selector=$((selector + 1))
    done
  fi
  echo "fuzz: $target, ${limit[0]#-} from $(ls "$corpus" | wc -l) inputs"
  start=$(date +%s)
  if ! "$build/fuzz/${target}_fuzzer" "${limit[@]}" -timeout=10 -rss_limit_mb=2048 -max_len="${max_len[$target]}" \
      -artifact_prefix="$findings/" -print_final_stats=1 "$corpus" >"$build/$target.log" 2>&1; then
    status=1
    grep -E "ERROR|SUMMARY|Test unit written" "$build/$target.log" || tail -20 "$build/$target.log"
  fi
  executed="$(grep -o 'stat::number_of_executed_units: [0-9]*' "$build/$target.log" | grep -o '[0-9]*$' || echo 0)"
  echo "fuzz: $target: $executed executions in $(( $(date +%s) - start )) s; findings: $(ls "$findings" | wc -l)"
done
exit $status
