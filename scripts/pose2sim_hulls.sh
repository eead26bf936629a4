#!/usr/bin/env bash
# The real lab end to end (../shared/realdata/pose2sim-demo, or $MMT_REALDATA): the four videos
# imported with the Qualisys rig (docs/realdata/qualisys_rig.yaml), segmented without a clean plate
# (the sequence's median), and every frame's visual hull carved and reprojected: strict, and with
# one bad mask of four forgiven. Writes runs/pose2sim/ and the figures of docs/realdata.md:
# docs/realdata/pose2sim_hulls.csv (per frame and setting: height, volume, coverage and spill per
# camera) and the coverage pictures of frame 50, runs/pose2sim/coverage_frame50_miss*.png (the strict
# one scaled to 800 pixels wide as docs/images/pose2sim_coverage_frame50.png).
#   scripts/pose2sim_hulls.sh [voxel, default 2cm]
set -euo pipefail
cd "$(dirname "$0")/.."
voxel=${1:-2cm}
data=${MMT_REALDATA:-../shared/realdata}/pose2sim-demo
mmt=${MMT_BUILD_DIR:-build/release}/apps/mmt/mmt
cap=runs/pose2sim
v=$data/videos
# The cameras are synchronised (the data set's README); --offsets auto is reported beside it.
"$mmt" import video --videos "$v/cam01.mp4,$v/cam02.mp4,$v/cam03.mp4,$v/cam04.mp4" --rig docs/realdata/qualisys_rig.yaml \
  --out "$cap" --sequence walk --crop-to-videos | tee "$cap.import.txt"
# Phone video's compression noise (sigma about 4 levels) and its holes.
"$mmt" segment --capture "$cap" --sequence walk --method median --noise 4 --close 3 --fill-holes 0.002 | tee "$cap.segment.txt"
frames=$(python3 -c "import json; print(next(s['frames'] for s in json.load(open('$cap/capture.json'))['sequences'] if s['name'] == 'walk'))")
mkdir -p "$cap/hulls"
for miss in 0 0.25; do
  for ((f = 0; f < frames; f++)); do
    extra=()
    if ((f == 50)); then extra=(--coverage-png "$cap/coverage_frame50_miss$miss.png"); fi
    "$mmt" hull --capture "$cap" --sequence walk --frame "$f" --voxel "$voxel" --miss-fraction "$miss" --out "$cap/hulls/$miss-$f.ply" \
      --coverage "$cap/hulls/$miss-$f.csv" --json "$cap/hulls/$miss-$f.json" "${extra[@]}" > /dev/null
  done
done
python3 - "$cap" "$frames" > docs/realdata/pose2sim_hulls.csv <<'PY'
import csv, json, sys
cap, frames = sys.argv[1], int(sys.argv[2])
cams = None
for miss in ("0", "0.25"):
    for f in range(frames):
        m = json.load(open(f"{cap}/hulls/{miss}-{f}.json"))["metrics"]
        rows = list(csv.DictReader(open(f"{cap}/hulls/{miss}-{f}.csv")))
        if cams is None:
            cams = [r["camera"] for r in rows]
            print(",".join(["miss_fraction", "frame", "height_m", "volume_m3"] + [f"coverage_{c}" for c in cams] + [f"spill_{c}" for c in cams]))
        cov = [float(r["coverage"]) for r in rows]
        spill = [float(r["spill_fraction"]) for r in rows]
        print(",".join([miss, str(f), f"{m['height_m']:.3f}", f"{m['volume_m3']:.4f}"] + [f"{x:.4f}" for x in cov] + [f"{x:.4f}" for x in spill]))
PY
echo "wrote docs/realdata/pose2sim_hulls.csv"
ffmpeg -loglevel error -y -i "$cap/coverage_frame50_miss0.png" -vf scale=800:-1 docs/images/pose2sim_coverage_frame50.png
