# paper.yaml through the earlier camera, four point samples a pixel averaged (aliased wherever the
# albedo has edges of a pixel or two), for comparison with every scene's area sensor (issue 25).
name: paper_point4
seed: 7
fps: 30
sensor: {model: point4}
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
