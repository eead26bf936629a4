# paper.yaml's ring with four cameras instead of eight (90 degrees apart), images as paper.yaml's:
# what halving the cameras costs a visual hull, beside pose2sim_rig.yaml (docs/realdata.md).
name: paper_four
seed: 7
fps: 30
rig: {cameras: 4, radius_m: 3.5, height_m: 1.3, look_at: [0.0, 0.0, 0.95], focal_px: 600, width: 640, height: 480}
studio:
  floor: true
  walls: false
subjects: [subject1]
sequences:
  - {name: turntable, type: turntable, frames: 30, revolutions: 1.0}
truth:
  depth: true
  labels: true
  surfaces: first
