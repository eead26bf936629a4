#!/usr/bin/env bash
# Install what is missing, build Release, run every test through ctest.
#   scripts/test.sh [extra ctest options, e.g. -L motion or -R Bvh]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh Release
build_dir=${MMT_BUILD_DIR:-build/release}
ctest --test-dir "$build_dir" -j "${MMT_JOBS:-$(nproc)}" --output-on-failure --timeout 600 "$@"
