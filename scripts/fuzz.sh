#!/usr/bin/env bash
# Builds the libFuzzer harnesses (fuzz/) with Debian's clang, instrumented with ASan and UBSan, in
# build-fuzz/, and runs each for SECONDS (default 30) on its seed corpus fuzz/corpus/<harness>/.
# Inputs it finds go to build-fuzz/corpus/<harness>/ (the seeds in the repository stay as they are),
# a crash, leak, timeout or out-of-memory input to build-fuzz/artifacts/, and the run fails.
# Usage: bash scripts/fuzz.sh [SECONDS] [HARNESS ...]
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
seconds=${1:-30}
shift || true
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || harnesses=(fuzz_scene fuzz_run_file fuzz_results_line fuzz_params)
build="$root/build-fuzz"

flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
# The harnesses read files through the C++ library alone: no Python module here.
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DKDRRF_BUILD_PYTHON=OFF \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DKDRRF_BUILD_TESTS=OFF -DKDRRF_BUILD_BENCHMARKS=OFF -DKDRRF_BUILD_FUZZERS=ON >/dev/null
cmake --build "$build" -j"$(nproc)" --target "${harnesses[@]}"

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan-suppressions.txt:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
mkdir -p "$build/artifacts"
for h in "${harnesses[@]}"; do
  mkdir -p "$build/corpus/$h"
  echo "== $h: $seconds s"
  # -timeout: an input that takes 10 s is a hang; -rss_limit_mb: the 2 GB one mjData of the most
  # objects allowed would take, and some room.
  log="$build/$h.log"
  rc=0
  # The harness's CPU time (user + sys), which is what "fuzzed for N CPU-minutes" means on shared
  # cores: wall time overstates it when other work runs.
  TIMEFORMAT="cpu: %U s user + %S s sys, %R s wall"
  { time "$build/$h" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=3072 -print_final_stats=1 \
    -artifact_prefix="$build/artifacts/$h-" "$build/corpus/$h" "$root/fuzz/corpus/$h" >"$log" 2>&1 || rc=$?; } 2>"$build/$h.time"
  cat "$build/$h.time"
  grep -E "^#[0-9]+[[:space:]]+(INITED|DONE)|^stat::(number_of_executed_units|peak_rss_mb)" "$log" || true
  if [ "$rc" -ne 0 ]; then
    tail -n 60 "$log"
    echo "fuzz.sh: $h failed (exit $rc); the input is in $build/artifacts/"
    exit 1
  fi
done
echo "fuzz.sh: ${#harnesses[@]} harnesses ran ${seconds} s each without a crash, leak or hang"
