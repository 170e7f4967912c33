#!/usr/bin/env bash
# Builds the threaded tests with ThreadSanitizer (our code instrumented; LibTorch and libgomp are not) in
# build-tsan/ and runs them: the background trainer and the explorer's training session. Any report of a
# race fails the run (TSAN_OPTIONS halt_on_error=1).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${N3DMM_TSAN_BUILD_DIR:-$root/build-tsan}"
jobs="${N3DMM_JOBS:-$(nproc)}"
cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DN3DMM_SANITIZE_THREAD=ON \
  -DN3DMM_BUILD_GUI=ON -DN3DMM_WERROR=ON >/dev/null
cmake --build "$build_dir" -j "$jobs" --target n3dmm_model_tests n3dmm_ui_tests
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 ${TSAN_OPTIONS:-}"
"$build_dir/tests/n3dmm_model_tests" --gtest_filter='BackgroundTrainer*'
"$build_dir/tests/n3dmm_ui_tests" --gtest_filter='TrainingSession*'
