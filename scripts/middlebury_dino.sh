#!/usr/bin/env bash
# The visual hull of the Middlebury dino (../shared/realdata/middlebury-dino, or $MMT_REALDATA):
# import as a capture folder (silhouettes by the data set's recipe), carve at 0.5 mm in its bounding
# box, reproject into every good view. Writes runs/dino/ and the figures of docs/alignment.md:
# docs/dino_coverage.csv, docs/images/dino_coverage.png, docs/images/dino_hull.png.
#   scripts/middlebury_dino.sh [voxel, default 0.5mm]
set -euo pipefail
cd "$(dirname "$0")/.."
voxel=${1:-0.5mm}
data=${MMT_REALDATA:-../shared/realdata}/middlebury-dino
mmt=${MMT_BUILD_DIR:-build/release}/apps/mmt/mmt
run=()
if [[ -z "${DISPLAY:-}" ]]; then run=(xvfb-run -a -s "-noreset -screen 0 1280x1024x24"); fi
"$mmt" import middlebury --dir "$data" --out runs/dino
"${run[@]}" "$mmt" hull --capture runs/dino --sequence object --voxel "$voxel" --out runs/dino/hull.ply --grid runs/dino/hull.occ \
  --coverage docs/dino_coverage.csv --coverage-png docs/images/dino_coverage.png --snapshot docs/images/dino_hull.png \
  --json runs/dino/hull.json
