#!/usr/bin/env bash
# Install what is missing, build, run every test through ctest. Phases (MMT_TEST_PHASES, comma-
# separated; default "sanitize,e2e,fuzz"):
#   build     the Release build (build/release: what scripts/demo.sh runs), no tests;
#   release   the Release build and every test on it;
#   sanitize  every test but the long end-to-end runs (label e2e) on the build with AddressSanitizer
#             + UndefinedBehaviorSanitizer (build/sanitize: -O2, no benchmarks; a report fails the
#             test that made it);
#   e2e       the Release build and the long end-to-end runs (label e2e: mmt model build, the quick
#             demo, mmt bench all --quick, notebook 004, mmt started once per numeric option) on it;
#   fuzz      each libFuzzer harness for MMT_FUZZ_SECONDS (default 20) from its seeds (scripts/fuzz.sh).
#   scripts/test.sh [extra ctest options, e.g. -L motion or -R Bvh]   (to every ctest run)
# The default runs each test once, to stay inside CI's time (docs/reliability.md): instrumented,
# except the long end-to-end runs, whose instrumented Ceres and Eigen took half the suite's
# time; MMT_TEST_PHASES=release scripts/test.sh runs the whole suite on the Release build.
set -euo pipefail
cd "$(dirname "$0")/.."
phases=${MMT_TEST_PHASES:-sanitize,e2e,fuzz}
jobs=${MMT_JOBS:-$(nproc)}
start=$SECONDS
run_phase() { [[ ",$phases," == *",$1,"* ]]; }
elapsed() { echo "test.sh: $1 took $((SECONDS - $2)) s"; }

if run_phase build || run_phase release; then
  t=$SECONDS
  scripts/setup.sh Release
  if run_phase release; then
    ctest --test-dir "${MMT_BUILD_DIR:-build/release}" -j "$jobs" --output-on-failure --timeout 600 "$@"
  fi
  elapsed "release" $t
fi

if run_phase sanitize; then
  t=$SECONDS
  # Leaks are reported too (LeakSanitizer, part of ASan). intercept_tls_get_addr=0: GCC 12's runtime
  # still finds dynamic TLS blocks by a header heuristic of glibc before 2.25 (fixed upstream in
  # 2023), which now and then takes a malloc'd block for one and reads a wrong range, and the
  # leak check's tracer dies at exit ("Tracer caught signal 11", notebook 001 in a CI run).
  # Without the interceptor the blocks stay reachable from the scanned thread control blocks.
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=0:intercept_tls_get_addr=0}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
  MMT_BUILD_DIR=build/sanitize MMT_CMAKE_ARGS="-DMMT_SANITIZE=ON -DMMT_BUILD_BENCHMARKS=OFF" scripts/setup.sh Release
  # A new build folder has no timings for ctest to start the longest tests first by: seed them
  # with the seconds the long ones took here (tests/sanitize_costs.txt, ctest's cost-data format),
  # or a 14-minute test started last would finish long after the rest.
  costs=build/sanitize/Testing/Temporary/CTestCostData.txt
  if [[ ! -s $costs ]]; then mkdir -p "$(dirname "$costs")" && cp tests/sanitize_costs.txt "$costs"; fi
  ctest --test-dir build/sanitize -j "$jobs" --output-on-failure --timeout 1500 -LE e2e "$@"
  elapsed "sanitize (build and tests)" $t
fi

if run_phase e2e && ! run_phase release; then
  t=$SECONDS
  scripts/setup.sh Release
  costs=build/release/Testing/Temporary/CTestCostData.txt  # longest first, as above
  if [[ ! -s $costs ]]; then mkdir -p "$(dirname "$costs")" && cp tests/e2e_costs.txt "$costs"; fi
  ctest --test-dir build/release -j "$jobs" --output-on-failure --timeout 900 -L e2e "$@"
  elapsed "e2e (Release build and tests)" $t
fi

if run_phase fuzz; then
  t=$SECONDS
  scripts/fuzz.sh "${MMT_FUZZ_SECONDS:-20}"  # every harness
  elapsed "fuzz (build and runs)" $t
fi
echo "test.sh: phases $phases passed in $((SECONDS - start)) s"
