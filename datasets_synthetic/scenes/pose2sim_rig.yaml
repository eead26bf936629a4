# Four cameras placed as the real lab's (pose2sim-demo, their Qualisys calibration imported in
# docs/realdata.md), images scaled to a quarter (272x480): what four cameras cost a visual hull,
# beside paper.yaml's ring of eight (`mmt bench hull --scene` both; docs/realdata.md).
name: pose2sim_rig
seed: 7
fps: 30
rig: {file: ../../docs/realdata/qualisys_rig.yaml, scale: 0.25}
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
