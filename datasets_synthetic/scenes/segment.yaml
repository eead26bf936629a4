# Silhouettes from real-looking backgrounds, for `mmt bench segment`: the busy studio (textured
# floor and walls; clean plates written to background/), ceiling lights whose shadows fall on the
# floor, sensor noise. The subject walks, so a background learned over the sequence (median, MOG2,
# KNN) sees the floor behind every place it passes. The exact masks are in truth/.
name: segment
seed: 23
fps: 30
rig: {cameras: 8, width: 640, height: 480, focal_px: 600}
studio: {floor: true, walls: true}
subjects: [subject1]
sequences:
  - {name: walk, type: walk, frames: 60}
effects:
  background: {threshold: 30}
  lighting: {lights: 4, height_m: 3.0, radius_m: 1.5, ambient: 0.35}
  noise: {sigma: 2.0}
