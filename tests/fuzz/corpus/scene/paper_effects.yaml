# The paper's setting with the imperfections of a real studio that the accuracy benchmarks ask for:
# sensor noise, silhouette errors and calibration error.
name: paper_effects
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
subjects: [subject1, subject2, subject3]
sequences:
  - {name: turntable, type: turntable, frames: 30, revolutions: 1.0}
  - {name: exercise, type: exercises, frames: 24}
  - {name: throw, type: throw, frames: 60}
  - {name: kungfu, type: kungfu, frames: 90}
  - {name: walk, type: walk, frames: 60}
effects:
  noise: {sigma: 3.0}
  silhouette: {erode_px: 0, dilate_px: 0, holes: 2, hole_radius_px: 2, blobs: 2, blob_radius_px: 3}
  calibration_error: {rotation_deg: 0.1, translation_mm: 3.0, focal_percent: 0.3}
