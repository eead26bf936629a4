#!/usr/bin/env bash
# libFuzzer on every reader of outside input: BVH, ASF/AMC, rig YAML, scene YAML, PLY, model.yaml,
# capture.json, PNG masks (as the hull reads them), bench records (render.json, transfer.json).
#   scripts/fuzz.sh [seconds per harness, default 60] [harness ...]
# Builds build/fuzz with clang (-DMMT_FUZZ=ON: coverage, AddressSanitizer, UBSan), seeds each
# corpus from tests/fuzz/corpus/<harness>/, the project's scenes and ../shared/realdata (when
# present), runs each harness for the given time (one a core, side by side) and stops it at its
# first crash, hang (10 s an input) or leak, leaving the input in build/fuzz/artifacts/<harness>/.
# Every crash found becomes a regression test (tests/fuzz/regressions/, replayed by ctest's
# fuzz_regressions test).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
harnesses=("$@")
if [[ ${#harnesses[@]} -eq 0 ]]; then harnesses=(bvh asf_amc rig scene ply model_yaml capture_json png_mask report); fi
scripts/setup.sh --deps-only
build=build/fuzz
launcher=()
if command -v ccache > /dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER="$PWD/scripts/ccache-launcher" -DCMAKE_C_COMPILER_LAUNCHER="$PWD/scripts/ccache-launcher")  # as scripts/setup.sh
fi
CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMMT_FUZZ=ON \
  -DMMT_BUILD_TESTS=OFF -DMMT_BUILD_BENCHMARKS=OFF -DMMT_BUILD_NOTEBOOKS=OFF "${launcher[@]}" > "$build.configure.log" 2>&1 \
  || { cat "$build.configure.log"; exit 1; }
targets=()
for h in "${harnesses[@]}"; do targets+=("fuzz_$h"); done
cmake --build "$build" -j "${MMT_JOBS:-$(nproc)}" --target "${targets[@]}"
realdata=${MMT_REALDATA:-../shared/realdata}
# One harness: its corpus seeded, run for the given time; prints a summary, returns 1 on a finding.
run_one() {
  local h=$1 corpus="$build/corpus/$1"
  mkdir -p "$corpus" "$build/artifacts/$h"
  cp tests/fuzz/corpus/"$h"/* "$corpus"/ 2> /dev/null || true
  case $h in
    scene) cp datasets_synthetic/scenes/*.yaml "$corpus"/ ;;
    bvh) [[ -f $realdata/cmu-mocap/01_01.bvh ]] && head -c 60000 "$realdata/cmu-mocap/01_01.bvh" > "$corpus/cmu_01_01_head.bvh" ;;
    asf_amc) if [[ -f $realdata/cmu-mocap/01.asf ]]; then
        { cat "$realdata/cmu-mocap/01.asf"; printf '\0'; head -n 120 "$realdata/cmu-mocap/01_01.amc"; } > "$corpus/cmu_01_01_head.asfamc"
      fi ;;
  esac
  echo "fuzz_$h: $(ls "$corpus" | wc -l) seeds, ${seconds} s"
  local rc=0
  if ! "$build/tests/fuzz/fuzz_$h" "$corpus" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 -max_len=262144 \
       -artifact_prefix="$build/artifacts/$h/" -print_final_stats=1 > "$build/fuzz_$h.log" 2>&1; then
    echo "fuzz_$h: FAILED (log $build/fuzz_$h.log, input in $build/artifacts/$h/)"
    tail -n 40 "$build/fuzz_$h.log"
    rc=1
  fi
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$build/fuzz_$h.log" | sed "s/^/fuzz_$h: /" || true
  return $rc
}
# Each harness is single-threaded: as many run at once as there are jobs (MMT_JOBS, default every
# core), so each still gets a core for its whole time. Summaries print in harness order.
parallel=${MMT_JOBS:-$(nproc)}
for h in "${harnesses[@]}"; do
  while (( $(jobs -rp | wc -l) >= parallel )); do wait -n || true; done
  rm -f "$build/fuzz_$h.rc"
  { if run_one "$h" > "$build/fuzz_$h.summary" 2>&1; then echo 0; else echo 1; fi > "$build/fuzz_$h.rc"; } &
done
wait
status=0
for h in "${harnesses[@]}"; do
  cat "$build/fuzz_$h.summary"
  [[ $(cat "$build/fuzz_$h.rc" 2> /dev/null) == 0 ]] || status=1
done
exit $status
