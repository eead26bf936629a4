#!/usr/bin/env bash
# Install what is missing, build, run every test through ctest, in three phases:
#   release   the Release build (build/release), every test;
#   sanitize  the same suite built with AddressSanitizer + UndefinedBehaviorSanitizer
#             (build/sanitize: -O2, assertions on, no benchmarks), every test;
#   fuzz      each libFuzzer harness for MMT_FUZZ_SECONDS (default 30) from its seeds (scripts/fuzz.sh).
#   scripts/test.sh [extra ctest options, e.g. -L motion or -R Bvh]
# Environment: MMT_TEST_PHASES (default "release,sanitize,fuzz"; extra ctest options go to the
# first two), MMT_FUZZ_SECONDS, MMT_JOBS.
set -euo pipefail
cd "$(dirname "$0")/.."
phases=${MMT_TEST_PHASES:-release,sanitize,fuzz}
jobs=${MMT_JOBS:-$(nproc)}
start=$SECONDS
run_phase() { [[ ",$phases," == *",$1,"* ]]; }
elapsed() { echo "test.sh: $1 took $(($SECONDS - $2)) s"; }

if run_phase release; then
  t=$SECONDS
  scripts/setup.sh Release
  build_dir=${MMT_BUILD_DIR:-build/release}
  ctest --test-dir "$build_dir" -j "$jobs" --output-on-failure --timeout 600 "$@"
  elapsed "release (build and tests)" $t
fi

if run_phase sanitize; then
  t=$SECONDS
  # Leaks are reported too (LeakSanitizer, part of ASan); a report fails the test that made it.
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=0}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
  MMT_BUILD_DIR=build/sanitize MMT_CMAKE_ARGS="-DMMT_SANITIZE=ON -DMMT_BUILD_BENCHMARKS=OFF -DCMAKE_CXX_FLAGS_RELEASE=-O2 -DCMAKE_C_FLAGS_RELEASE=-O2" \
    scripts/setup.sh Release
  ctest --test-dir build/sanitize -j "$jobs" --output-on-failure --timeout 1200 "$@"
  elapsed "sanitize (build and tests)" $t
fi

if run_phase fuzz; then
  t=$SECONDS
  scripts/fuzz.sh "${MMT_FUZZ_SECONDS:-30}"
  elapsed "fuzz (build and runs)" $t
fi
echo "test.sh: all phases ($phases) passed in $(($SECONDS - start)) s"
