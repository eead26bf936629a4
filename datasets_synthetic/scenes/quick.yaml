# Small and fast, for tests: one subject, four cameras at 160x120, a few frames of each kind
# (every joint's exercise, each in 6 frames: enough for the exercise readers' tests, too few for
# `mmt model build`, which refuses it; demo_quick.yaml is the smallest scene it builds a model of).
name: quick
seed: 3
fps: 30
rig:
  cameras: 4
  radius_m: 3.5
  height_m: 1.3
  look_at: [0.0, 0.0, 0.95]
  focal_px: 150
  width: 160
  height: 120
subjects:
  - {name: subject1, base: subject1, cell_m: 0.015, target_edge_m: 0.025}
sequences:
  - {name: turntable, type: turntable, frames: 6}
  - {name: exercise, type: exercises, frames: 6}
  - {name: throw, type: throw, frames: 4}
  - {name: kungfu, type: kungfu, frames: 4}
