# Four cameras placed as the real lab's (pose2sim-demo, their Qualisys calibration imported in
# docs/realdata.md), images scaled to a half (544x960): pose2sim_rig.yaml at twice the image size,
# to tell the cost of the image size from that of four cameras (docs/realdata.md).
name: pose2sim_rig_half
seed: 7
fps: 30
rig: {file: ../../docs/realdata/qualisys_rig.yaml, scale: 0.5}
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
