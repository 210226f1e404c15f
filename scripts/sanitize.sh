#!/usr/bin/env bash
# ASan + UBSan (g++) build of the library, the kdrrf binary and the whole test suite in
# build-sanitize/, then the suite under them. Any sanitizer report fails the run: UBSan does not
# recover, ASan stops at its first error, and LeakSanitizer fails a test that leaks.
# Usage: bash scripts/sanitize.sh [extra ctest arguments]
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
build="$root/build-sanitize"
start=$(date +%s)

flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
# -O1: ASan's recommended level; the suite runs about twice as slow as in Release.
# -DKDRRF_BUILD_PYTHON=OFF: an ASan-instrumented module would need libasan preloaded into
# python3 (LD_PRELOAD) and reports CPython's own allocations; the module's C++ is the library the
# rest of this suite checks, and the Release suite runs its pytest tests.
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DKDRRF_BUILD_PYTHON=OFF \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" -DKDRRF_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" -j"$(nproc)"

# detect_leaks: on, with the suppressions for MuJoCo's and OMPL's own one-time allocations
# (each entry says why). abort_on_error: a report ends the test with a failure, never a pass.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=0"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan-suppressions.txt:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# -LE gl: the tests that render through Mesa (EGL on llvmpipe, perception_test) are left out. They
# have not been checked under ASan/LSan yet: Mesa and LLVM's JIT keep process-lifetime allocations
# (the EGL display is never terminated, by design: perception/headless_gl.h) that LSan would need
# suppressions for, and those must be measured, not guessed. The Release suite runs them.
ctest --test-dir "$build" -j"$(nproc)" --output-on-failure -LE gl "$@"
echo "sanitize.sh: ASan + UBSan suite passed in $(( $(date +%s) - start )) s"
