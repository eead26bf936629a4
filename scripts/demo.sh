#!/usr/bin/env bash
# The main job: install what is missing, build Release, run `mmt demo` on the built-in synthetic
# default. Output: runs/demo/ (report.md, demo.json, video, snapshot, every stage's files).
#   scripts/demo.sh [extra mmt demo options, e.g. --quick or --out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh Release
build_dir=${MMT_BUILD_DIR:-build/release}
# VTK renders through X; without a display, give it a virtual one.
run=()
if [[ -z "${DISPLAY:-}" ]]; then run=(xvfb-run -a -s "-noreset -screen 0 1280x1024x24"); fi
"${run[@]}" "$build_dir/apps/mmt/mmt" demo "$@"
