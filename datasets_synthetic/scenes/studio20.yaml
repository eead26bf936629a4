# A real studio's size (issue 27): twenty cameras at 1024x768 on a 4 m circle, one subject on the
# turntable and throwing. Its visual hull at 5 mm (mmt bench hull --scene ... ) is the second hull
# row of docs/performance.md. Clean: exact images through the default area sensor.
name: studio20
seed: 11
fps: 30
rig:
  cameras: 20
  radius_m: 4.0
  height_m: 1.4
  look_at: [0.0, 0.0, 0.95]
  focal_px: 900
  width: 1024
  height: 768
studio:
  floor: true
  walls: false
subjects: [subject1]
sequences:
  - {name: turntable, type: turntable, frames: 12, revolutions: 1.0}
  - {name: throw, type: throw, frames: 10}
truth:
  depth: false
  labels: false
  surfaces: first
