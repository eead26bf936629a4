# The paper's setting: eight cameras at 640x480 evenly spaced around the capture area, three
# subjects, each on the turntable (one revolution over 30 frames), exercising every joint, throwing,
# doing kung fu and walking. Clean: no effect is named, so images are exact: the light each pixel
# integrates through the default area sensor (point spread 0.5 px, supersample 4: 64 samples a pixel).
name: paper
seed: 7
fps: 30
rig:
  cameras: 8
  radius_m: 3.5
  height_m: 1.3
  look_at: [0.0, 0.0, 0.95]
  focal_px: 600
  width: 640
  height: 480
studio:
  floor: true
  walls: false
subjects: [subject1, subject2, subject3]
sequences:
  - {name: turntable, type: turntable, frames: 30, revolutions: 1.0}
  - {name: exercise, type: exercises, frames: 24}
  - {name: throw, type: throw, frames: 60}
  - {name: kungfu, type: kungfu, frames: 90}
  - {name: walk, type: walk, frames: 60}
truth:
  depth: true
  labels: true
  surfaces: first
