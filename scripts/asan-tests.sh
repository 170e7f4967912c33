#!/usr/bin/env bash
# Builds everything with AddressSanitizer and UndefinedBehaviorSanitizer (our code instrumented; LibTorch,
# Mesa and the other system libraries are not) in build-asan/ and runs the whole test suite there, GL tests
# under Xvfb. Any sanitizer report fails the test that triggered it. The package test is left out: an
# instrumented build is not one to package.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${N3DMM_ASAN_BUILD_DIR:-$root/build-asan}"
bash "$root/scripts/install-deps.sh"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DN3DMM_SANITIZE_ADDRESS=ON \
  -DN3DMM_BUILD_GUI=ON -DN3DMM_WERROR=ON >/dev/null
cmake --build "$build" -j "${N3DMM_JOBS:-$(nproc)}"
# Leaks: LibTorch and Mesa keep process-lifetime allocations that LeakSanitizer would report at exit;
# leaks of our own code are what the fuzzers look for (scripts/fuzz.sh). ODR: LibTorch's own duplicates.
export ASAN_OPTIONS="detect_leaks=0:detect_odr_violation=0:abort_on_error=1:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}"
cd "$build"
xvfb-run -a -s "-screen 0 1280x1024x24" ctest --output-on-failure -j "$(nproc)" --timeout 1800 -E PackageInstallTest
