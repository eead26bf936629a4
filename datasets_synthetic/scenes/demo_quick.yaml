# The main job's quick preset (mmt demo --quick, for tests): one subject, eight cameras at 256x192,
# a 12-frame turntable and 12-frame exercises, 30 frames (a second) of throw and kung fu: small,
# but every figure means something (8 frames of each had tracked at 71 mm with no planted foot;
# 30 frames track at 13 mm, and the throw plants its feet). The subject performs its own tracked
# motions.
name: demo_quick
seed: 5
fps: 30
rig: {cameras: 8, radius_m: 3.5, height_m: 1.3, look_at: [0.0, 0.0, 0.95], focal_px: 240, width: 256, height: 192}
studio:
  floor: true
  walls: false
subjects:
  - {name: subject1, base: subject1, cell_m: 0.012, target_edge_m: 0.02}
sequences:
  - {name: turntable, type: turntable, frames: 12}
  - {name: exercise, type: exercises, frames: 12}
  - {name: throw, type: throw, frames: 30}
  - {name: kungfu, type: kungfu, frames: 30}
truth:
  depth: true
  labels: true
  surfaces: first
