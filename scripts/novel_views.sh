#!/usr/bin/env bash
# Novel views of real captures, leave-one-camera-out (mmt bench novel): the Middlebury dino
# (runs/dino, from scripts/middlebury_dino.sh) at its default voxel, and the real lab
# (runs/pose2sim, from scripts/pose2sim_hulls.sh) in five frames at 2 cm. Writes the figures of
# docs/rendering.md and docs/realdata.md: docs/novel_dino.json, docs/images/dino_novel.png (six of
# the 15 cameras of runs/dino/novel.png),
# docs/realdata/pose2sim_novel.csv (per frame and camera), runs/pose2sim/novel_frame*.json and the
# pose2sim pictures runs/pose2sim/novel_frame*.png (frame 50's scaled to 1200 pixels wide as
# docs/images/pose2sim_novel_frame50.png).
#   scripts/novel_views.sh
set -euo pipefail
cd "$(dirname "$0")/.."
mmt=${MMT_BUILD_DIR:-build/release}/apps/mmt/mmt
[[ -d runs/dino ]] || scripts/middlebury_dino.sh
[[ -d runs/pose2sim ]] || scripts/pose2sim_hulls.sh
"$mmt" bench novel --capture runs/dino --figure runs/dino/novel.png --json docs/novel_dino.json
# The docs keep its first two rows (six cameras; a row is a 222-pixel tile), scaled to 1400 wide.
ffmpeg -loglevel error -y -i runs/dino/novel.png -vf "crop=iw:444:0:0,scale=1400:-1" docs/images/dino_novel.png
frames=(10 30 50 70 90)
for f in "${frames[@]}"; do
  "$mmt" bench novel --capture runs/pose2sim --sequence walk --frame "$f" --voxel 2cm \
    --figure "runs/pose2sim/novel_frame$f.png" --json "runs/pose2sim/novel_frame$f.json" > /dev/null
done
python3 - "${frames[@]}" > docs/realdata/pose2sim_novel.csv <<'PY'
import json, sys
keys = ["psnr_db", "ssim", "psnr_mesh_db", "ssim_mesh", "coverage", "psnr_covered_db"]
print(",".join(["frame", "camera"] + keys))
for f in sys.argv[1:]:
    m = json.load(open(f"runs/pose2sim/novel_frame{f}.json"))["metrics"]
    cams = sorted({k.split(".", 1)[1] for k in m if k.startswith("psnr_db.")})
    for c in cams + ["mean"]:
        row = [m[k if c == "mean" else f"{k}.{c}"] for k in keys]
        print(",".join([f, c] + ["" if v is None else f"{v:.4f}" for v in row]))
PY
echo "wrote docs/realdata/pose2sim_novel.csv"
ffmpeg -loglevel error -y -i runs/pose2sim/novel_frame50.png -vf scale=1200:-1 docs/images/pose2sim_novel_frame50.png
